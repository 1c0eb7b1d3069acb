// The robot error vocabulary: a kind survives the trip through absl::Status, unmarked statuses get
// a kind from their code, and Spot's status enums map to the kinds the orchestrator acts on.
#include "common/spot_client/robot_error.h"

#include "common/spot_client/spot_errors.h"
#include "gtest/gtest.h"

namespace losae::spot {
namespace {

namespace api = bosdyn::api;
namespace gn = bosdyn::api::graph_nav;

TEST(RobotErrorTest, AKindSurvivesTheStatusAndKeepsACanonicalCode) {
  const absl::Status estop = MakeRobotError(RobotError::kEstopped, "motors cut");
  EXPECT_EQ(estop.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(estop.message(), "motors cut");
  EXPECT_EQ(RobotErrorOf(estop), RobotError::kEstopped);
  EXPECT_TRUE(IsRobotError(estop, RobotError::kEstopped));
  EXPECT_EQ(RobotErrorOf(MakeRobotError(RobotError::kLeaseLost, "x")), RobotError::kLeaseLost);
  EXPECT_EQ(RobotErrorName(RobotError::kNotLocalized), "not_localized");
  EXPECT_EQ(RobotErrorOf(absl::OkStatus()), std::nullopt);
}

TEST(RobotErrorTest, UnmarkedStatusesGetAKindFromTheirCode) {
  EXPECT_EQ(RobotErrorOf(absl::UnavailableError("down")), RobotError::kUnavailable);
  EXPECT_EQ(RobotErrorOf(absl::DeadlineExceededError("slow")), RobotError::kTimeout);
  EXPECT_EQ(RobotErrorOf(absl::UnauthenticatedError("who")), RobotError::kUnauthenticated);
  EXPECT_EQ(RobotErrorOf(absl::InternalError("?")), RobotError::kInternal);
  // A message that merely mentions an estop or a lease is not one.
  EXPECT_EQ(RobotErrorOf(absl::AbortedError("lease estop")), RobotError::kInternal);
}

TEST(RobotErrorTest, OnlyWhatStopsTheRobotStopsAllMotion) {
  for (RobotError kind : {RobotError::kEstopped, RobotError::kLeaseLost, RobotError::kNotPowered,
                          RobotError::kUnauthenticated}) {
    EXPECT_TRUE(StopsAllMotion(kind)) << RobotErrorName(kind);
  }
  for (RobotError kind : {RobotError::kStuck, RobotError::kNoRoute, RobotError::kUnavailable,
                          RobotError::kTimeout, RobotError::kFailed}) {
    EXPECT_FALSE(StopsAllMotion(kind)) << RobotErrorName(kind);
  }
}

TEST(SpotErrorsTest, StatusEnumsMapToTheKindsTheOrchestratorActsOn) {
  EXPECT_EQ(RobotErrorOf(FromPowerCommand(api::STATUS_ESTOPPED)), RobotError::kEstopped);
  EXPECT_EQ(RobotErrorOf(FromPowerCommand(api::STATUS_KEEPALIVE_MOTORS_OFF)),
            RobotError::kEstopped);
  EXPECT_TRUE(FromPowerCommand(api::STATUS_SUCCESS).ok());
  api::RobotCommandResponse command;
  command.set_status(api::RobotCommandResponse::STATUS_NOT_POWERED_ON);
  EXPECT_EQ(RobotErrorOf(FromRobotCommand(command)), RobotError::kNotPowered);
  command.set_status(api::RobotCommandResponse::STATUS_EXPIRED);
  EXPECT_EQ(RobotErrorOf(FromRobotCommand(command)), RobotError::kExpired);
  EXPECT_EQ(RobotErrorOf(FromNavigateTo(gn::NavigateToResponse::STATUS_NOT_LOCALIZED_TO_MAP, "w")),
            RobotError::kNotLocalized);
  EXPECT_EQ(RobotErrorOf(FromNavigateTo(gn::NavigateToResponse::STATUS_UNKNOWN_WAYPOINT, "w")),
            RobotError::kNoRoute);
  EXPECT_EQ(FromNavigationFeedback(gn::NavigationFeedbackResponse::STATUS_FOLLOWING_ROUTE, "w"),
            std::nullopt);
  EXPECT_EQ(RobotErrorOf(
                *FromNavigationFeedback(gn::NavigationFeedbackResponse::STATUS_LEASE_ERROR, "w")),
            RobotError::kLeaseLost);
  EXPECT_EQ(RobotErrorOf(*FromNavigationFeedback(
                gn::NavigationFeedbackResponse::STATUS_COMMAND_TIMED_OUT, "w")),
            RobotError::kExpired);
  api::LeaseUseResult lease;
  lease.set_status(api::LeaseUseResult::STATUS_REVOKED);
  EXPECT_EQ(RobotErrorOf(FromLeaseUseResult(lease)), RobotError::kLeaseLost);
  // BD's fetch gives up when the grasp planner waits for data at the edge; so does the client.
  const auto waiting = FromManipulationState(api::MANIP_STATE_GRASP_PLANNING_WAITING_DATA_AT_EDGE);
  ASSERT_TRUE(waiting.has_value());
  EXPECT_EQ(RobotErrorOf(*waiting), RobotError::kFailed);
  EXPECT_EQ(FromManipulationState(api::MANIP_STATE_MOVING_TO_GRASP), std::nullopt);
  EXPECT_TRUE(FromManipulationState(api::MANIP_STATE_GRASP_SUCCEEDED)->ok());
  // A response without a header is broken, as in BD's client.
  EXPECT_EQ(RobotErrorOf(FromCommonError(api::CommonError(), "x.Y")), RobotError::kInternal);
}

}  // namespace
}  // namespace losae::spot
