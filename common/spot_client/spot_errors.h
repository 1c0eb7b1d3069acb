// Spot's status enums and gRPC codes → the robot error vocabulary (robot_error.h), in one place.
// Internal to common/spot_client.
#ifndef LOSAE_COMMON_SPOT_CLIENT_SPOT_ERRORS_H_
#define LOSAE_COMMON_SPOT_CLIENT_SPOT_ERRORS_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "bosdyn/api/graph_nav/graph_nav.pb.h"
#include "bosdyn/api/header.pb.h"
#include "bosdyn/api/lease.pb.h"
#include "bosdyn/api/manipulation_api.pb.h"
#include "bosdyn/api/power.pb.h"
#include "bosdyn/api/robot_command.pb.h"
#include "common/spot_client/robot_error.h"
#include "grpcpp/support/status.h"

namespace losae::spot {

absl::Status FromTransport(const grpc::Status& status, absl::string_view operation);
absl::Status FromCommonError(const bosdyn::api::CommonError& error, absl::string_view operation);
absl::Status FromLeaseUseResult(const bosdyn::api::LeaseUseResult& result);
absl::Status FromAcquireLease(const bosdyn::api::AcquireLeaseResponse& response);
absl::Status FromPowerCommand(bosdyn::api::PowerCommandStatus status);
absl::Status FromRobotCommand(const bosdyn::api::RobotCommandResponse& response);
// The generic feedback status (field 100) of a running command: OK while processing.
absl::Status FromCommandFeedbackStatus(bosdyn::api::RobotCommandFeedbackStatus::Status status,
                                       absl::string_view command);
absl::Status FromNavigateTo(bosdyn::api::graph_nav::NavigateToResponse::Status status,
                            absl::string_view waypoint_id);
// nullopt while the route is being followed; OK when the goal is reached.
std::optional<absl::Status> FromNavigationFeedback(
    bosdyn::api::graph_nav::NavigationFeedbackResponse::Status status,
    absl::string_view waypoint_id);
absl::Status FromSetLocalization(bosdyn::api::graph_nav::SetLocalizationResponse::Status status);
// nullopt while the manipulation is still running; OK on success.
std::optional<absl::Status> FromManipulationState(bosdyn::api::ManipulationFeedbackState state);

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_SPOT_ERRORS_H_
