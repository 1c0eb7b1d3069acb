#include "common/spot_client/spot_errors.h"

#include "absl/strings/str_cat.h"
#include "common/runtime/grpc_status.h"

namespace losae::spot {

namespace api = bosdyn::api;
namespace gn = bosdyn::api::graph_nav;

absl::Status FromTransport(const grpc::Status& status, absl::string_view operation) {
  const absl::Status converted = runtime::FromGrpcStatus(status, operation);
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      return MakeRobotError(RobotError::kUnavailable, converted.message());
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return MakeRobotError(RobotError::kTimeout, converted.message());
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
      return MakeRobotError(RobotError::kUnauthenticated, converted.message());
    default:
      return converted;
  }
}

absl::Status FromCommonError(const api::CommonError& error, absl::string_view operation) {
  // CODE_UNSPECIFIED counts as an error, as in BD's client: a response without a header is broken.
  switch (error.code()) {
    case api::CommonError::CODE_OK:
      return absl::OkStatus();
    case api::CommonError::CODE_INVALID_REQUEST:
      return MakeRobotError(RobotError::kRejected,
                            absl::StrCat(operation, ": invalid request: ", error.message()));
    default:
      return MakeRobotError(
          RobotError::kInternal,
          absl::StrCat(operation, ": robot error ", api::CommonError::Code_Name(error.code()), " ",
                       error.message()));
  }
}

absl::Status FromLeaseUseResult(const api::LeaseUseResult& result) {
  if (result.status() == api::LeaseUseResult::STATUS_OK) return absl::OkStatus();
  return WithLeaseHolder(
      MakeRobotError(
          RobotError::kLeaseLost,
          absl::StrCat(
              "lease rejected by the robot: ", api::LeaseUseResult::Status_Name(result.status()),
              result.owner().client_name().empty()
                  ? ""
                  : absl::StrCat(" (now held by ", result.owner().client_name(), ")"))),
      result.owner().client_name());
}

absl::Status FromAcquireLease(const api::AcquireLeaseResponse& response) {
  if (response.status() == api::AcquireLeaseResponse::STATUS_OK) return absl::OkStatus();
  return WithLeaseHolder(
      MakeRobotError(
          RobotError::kLeaseLost,
          absl::StrCat("cannot acquire the body lease: ",
                       api::AcquireLeaseResponse::Status_Name(response.status()),
                       response.lease_owner().client_name().empty()
                           ? ""
                           : absl::StrCat(" (held by ", response.lease_owner().client_name(), ")"))),
      response.lease_owner().client_name());
}

absl::Status FromPowerCommand(api::PowerCommandStatus status) {
  const std::string message = absl::StrCat("power command: ", api::PowerCommandStatus_Name(status));
  switch (status) {
    case api::STATUS_SUCCESS:
    case api::STATUS_IN_PROGRESS:
      return absl::OkStatus();
    case api::STATUS_ESTOPPED:
    case api::STATUS_KEEPALIVE_MOTORS_OFF:
      return MakeRobotError(RobotError::kEstopped, message);
    case api::STATUS_FAULTED:
      return MakeRobotError(RobotError::kImpaired, message);
    case api::STATUS_COMMAND_IN_PROGRESS:
    case api::STATUS_OVERRIDDEN:
    case api::STATUS_SHORE_POWER_CONNECTED:
    case api::STATUS_BATTERY_MISSING:
    case api::STATUS_LICENSE_ERROR:
    case api::INCOMPATIBLE_HARDWARE_ERROR:
      return MakeRobotError(RobotError::kRejected, message);
    default:
      return MakeRobotError(RobotError::kInternal, message);
  }
}

absl::Status FromRobotCommand(const api::RobotCommandResponse& response) {
  const std::string message = absl::StrCat(
      "RobotCommand rejected: ", api::RobotCommandResponse::Status_Name(response.status()),
      response.message().empty() ? "" : absl::StrCat(" (", response.message(), ")"));
  switch (response.status()) {
    case api::RobotCommandResponse::STATUS_OK:
      return absl::OkStatus();
    case api::RobotCommandResponse::STATUS_NO_TIMESYNC:
      return MakeRobotError(RobotError::kNoTimeSync, message);
    case api::RobotCommandResponse::STATUS_EXPIRED:
      return MakeRobotError(RobotError::kExpired, message);
    case api::RobotCommandResponse::STATUS_NOT_POWERED_ON:
      return MakeRobotError(RobotError::kNotPowered, message);
    case api::RobotCommandResponse::STATUS_BEHAVIOR_FAULT:
      return MakeRobotError(RobotError::kImpaired, message);
    default:
      return MakeRobotError(RobotError::kRejected, message);
  }
}

absl::Status FromCommandFeedbackStatus(api::RobotCommandFeedbackStatus::Status status,
                                       absl::string_view command) {
  const std::string message =
      absl::StrCat(command, ": ", api::RobotCommandFeedbackStatus::Status_Name(status));
  switch (status) {
    case api::RobotCommandFeedbackStatus::STATUS_UNKNOWN:
    case api::RobotCommandFeedbackStatus::STATUS_PROCESSING:
      return absl::OkStatus();
    case api::RobotCommandFeedbackStatus::STATUS_COMMAND_TIMED_OUT:
      return MakeRobotError(RobotError::kExpired, message);
    case api::RobotCommandFeedbackStatus::STATUS_ROBOT_FROZEN:
      return MakeRobotError(RobotError::kImpaired, message);
    default:
      return MakeRobotError(RobotError::kFailed, message);
  }
}

absl::Status FromNavigateTo(gn::NavigateToResponse::Status status, absl::string_view waypoint_id) {
  const std::string message =
      absl::StrCat("NavigateTo ", waypoint_id, ": ", gn::NavigateToResponse::Status_Name(status));
  switch (status) {
    case gn::NavigateToResponse::STATUS_OK:
      return absl::OkStatus();
    case gn::NavigateToResponse::STATUS_NO_TIMESYNC:
      return MakeRobotError(RobotError::kNoTimeSync, message);
    case gn::NavigateToResponse::STATUS_EXPIRED:
      return MakeRobotError(RobotError::kExpired, message);
    case gn::NavigateToResponse::STATUS_ROBOT_IMPAIRED:
      return MakeRobotError(RobotError::kImpaired, message);
    case gn::NavigateToResponse::STATUS_UNKNOWN_WAYPOINT:
    case gn::NavigateToResponse::STATUS_NO_PATH:
      return MakeRobotError(RobotError::kNoRoute, message);
    case gn::NavigateToResponse::STATUS_LOST:
    case gn::NavigateToResponse::STATUS_NOT_LOCALIZED_TO_MAP:
    case gn::NavigateToResponse::STATUS_TOO_DISTANT:
    case gn::NavigateToResponse::STATUS_FEATURE_DESERT:
      return MakeRobotError(RobotError::kNotLocalized, message);
    case gn::NavigateToResponse::STATUS_STUCK:
      return MakeRobotError(RobotError::kStuck, message);
    default:
      return MakeRobotError(RobotError::kRejected, message);
  }
}

std::optional<absl::Status> FromNavigationFeedback(gn::NavigationFeedbackResponse::Status status,
                                                   absl::string_view waypoint_id) {
  const std::string message =
      absl::StrCat("navigation to ", waypoint_id,
                   " failed: ", gn::NavigationFeedbackResponse::Status_Name(status));
  switch (status) {
    case gn::NavigationFeedbackResponse::STATUS_FOLLOWING_ROUTE:
      return std::nullopt;
    case gn::NavigationFeedbackResponse::STATUS_REACHED_GOAL:
      return absl::OkStatus();
    case gn::NavigationFeedbackResponse::STATUS_NO_ROUTE:
      return MakeRobotError(RobotError::kNoRoute, message);
    case gn::NavigationFeedbackResponse::STATUS_NO_LOCALIZATION:
    case gn::NavigationFeedbackResponse::STATUS_LOST:
    case gn::NavigationFeedbackResponse::STATUS_NOT_LOCALIZED_TO_ROUTE:
      return MakeRobotError(RobotError::kNotLocalized, message);
    case gn::NavigationFeedbackResponse::STATUS_STUCK:
      return MakeRobotError(RobotError::kStuck, message);
    case gn::NavigationFeedbackResponse::STATUS_COMMAND_TIMED_OUT:
      return MakeRobotError(RobotError::kExpired, message);
    case gn::NavigationFeedbackResponse::STATUS_ROBOT_IMPAIRED:
    case gn::NavigationFeedbackResponse::STATUS_CONSTRAINT_FAULT:
      return MakeRobotError(RobotError::kImpaired, message);
    case gn::NavigationFeedbackResponse::STATUS_LEASE_ERROR:
      return MakeRobotError(RobotError::kLeaseLost, message);
    default:
      return MakeRobotError(RobotError::kFailed, message);
  }
}

absl::Status FromSetLocalization(gn::SetLocalizationResponse::Status status) {
  const std::string message =
      absl::StrCat("cannot localize: ", gn::SetLocalizationResponse::Status_Name(status));
  switch (status) {
    case gn::SetLocalizationResponse::STATUS_OK:
      return absl::OkStatus();
    case gn::SetLocalizationResponse::STATUS_ROBOT_IMPAIRED:
      return MakeRobotError(RobotError::kImpaired, message);
    default:
      return MakeRobotError(RobotError::kNotLocalized, message);
  }
}

std::optional<absl::Status> FromManipulationState(api::ManipulationFeedbackState state) {
  switch (state) {
    case api::MANIP_STATE_GRASP_SUCCEEDED:
      return absl::OkStatus();
    case api::MANIP_STATE_GRASP_FAILED:
    case api::MANIP_STATE_GRASP_PLANNING_NO_SOLUTION:
    case api::MANIP_STATE_GRASP_FAILED_TO_RAYCAST_INTO_MAP:
    // BD's fetch tutorial gives up here too: the grasp planner is waiting for data it will not get.
    case api::MANIP_STATE_GRASP_PLANNING_WAITING_DATA_AT_EDGE:
      return MakeRobotError(
          RobotError::kFailed,
          absl::StrCat("grasp failed: ", api::ManipulationFeedbackState_Name(state)));
    default:
      return std::nullopt;
  }
}

}  // namespace losae::spot
