#include "common/spot_client/estop_client.h"

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "bosdyn/api/estop.grpc.pb.h"
#include "common/logging/log.h"
#include "common/spot_client/robot_error.h"

namespace losae::spot {

namespace api = bosdyn::api;
using google::protobuf::util::TimeUtil;

namespace {

// BD's name for the role every estop configuration must have (SPOT_API.md §8).
constexpr char kPdbRooted[] = "PDB_rooted";

std::string LevelName(api::EstopStopLevel level) {
  std::string name = api::EstopStopLevel_Name(level);
  constexpr absl::string_view kPrefix = "ESTOP_LEVEL_";
  return absl::StartsWith(name, kPrefix) ? name.substr(kPrefix.size()) : name;
}

}  // namespace

absl::StatusOr<EstopState> EstopClient::State() {
  api::GetEstopSystemStatusResponse response;
  if (absl::Status status =
          connection_->Call("estop", &api::EstopService::Stub::GetEstopSystemStatus,
                            "GetEstopSystemStatus", api::GetEstopSystemStatusRequest(), &response);
      !status.ok()) {
    return status;
  }
  EstopState state;
  state.stopped = response.status().stop_level() != api::ESTOP_LEVEL_NONE;
  state.level = LevelName(response.status().stop_level());
  state.details = response.status().stop_level_details();
  std::lock_guard<std::mutex> lock(mu_);
  state.own_endpoint = keeping_alive_;
  state.last_check_in = last_check_in_;
  state.keep_alive_problem = keep_alive_problem_;
  return state;
}

absl::Status EstopClient::CheckNotStopped() {
  absl::StatusOr<EstopState> state = State();
  if (!state.ok()) return state.status();
  if (!state->stopped) return absl::OkStatus();
  std::string cause = state->details;
  if (!state->keep_alive_problem.empty())
    cause = absl::StrCat(cause.empty() ? "" : absl::StrCat(cause, "; "),
                         "this client's estop keep-alive: ", state->keep_alive_problem);
  return MakeRobotError(RobotError::kEstopped,
                        absl::StrCat("the robot is estopped (ESTOP_LEVEL_", state->level,
                                     cause.empty() ? "" : absl::StrCat(": ", cause), ")"));
}

absl::StatusOr<api::EstopCheckInResponse::Status> EstopClient::CheckIn(
    api::EstopStopLevel level) {
  api::EstopCheckInRequest request;
  {
    std::lock_guard<std::mutex> lock(mu_);
    *request.mutable_endpoint() = endpoint_;
    request.set_challenge(challenge_);
    request.set_response(~challenge_);
  }
  request.set_stop_level(level);
  api::EstopCheckInResponse response;
  if (absl::Status status = connection_->Call("estop", &api::EstopService::Stub::EstopCheckIn,
                                              "EstopCheckIn", request, &response);
      !status.ok()) {
    return status;
  }
  std::lock_guard<std::mutex> lock(mu_);
  // Every answer but "unknown endpoint" carries the next challenge, an incorrect one included.
  if (response.status() != api::EstopCheckInResponse::STATUS_ENDPOINT_UNKNOWN)
    challenge_ = response.challenge();
  if (response.status() == api::EstopCheckInResponse::STATUS_OK) {
    last_check_in_ = absl::Now();
    keep_alive_problem_.clear();
  }
  return response.status();
}

absl::Status EstopClient::ReplaceConfiguration() {
  const RobotConfig& config = connection_->config();
  api::SetEstopConfigRequest set;
  api::EstopEndpoint* mine = set.mutable_config()->add_endpoints();
  mine->set_role(kPdbRooted);
  mine->set_name(config.client_name);
  *mine->mutable_timeout() =
      TimeUtil::NanosecondsToDuration(absl::ToInt64Nanoseconds(config.estop_timeout));
  api::SetEstopConfigResponse response;
  const absl::Time deadline = absl::Now() + config.command_timeout;
  while (true) {
    api::GetEstopConfigResponse active;
    if (absl::Status status =
            connection_->Call("estop", &api::EstopService::Stub::GetEstopConfig, "GetEstopConfig",
                              api::GetEstopConfigRequest(), &active);
        !status.ok()) {
      return status;
    }
    set.set_target_config_id(active.active_config().unique_id());
    if (absl::Status status = connection_->Call("estop", &api::EstopService::Stub::SetEstopConfig,
                                                "SetEstopConfig", set, &response);
        !status.ok()) {
      return status;
    }
    if (response.status() == api::SetEstopConfigResponse::STATUS_SUCCESS) break;
    // Motors on under an endpoint this client does not hold (its own from before a restart, or
    // an operator's): the robot keeps its configuration until the motors stop.
    if (response.status() != api::SetEstopConfigResponse::STATUS_MOTORS_ON &&
        response.status() != api::SetEstopConfigResponse::STATUS_INVALID_ID) {
      return MakeRobotError(
          RobotError::kRejected,
          absl::StrCat("SetEstopConfig: ",
                       api::SetEstopConfigResponse::Status_Name(response.status())));
    }
    if (absl::Now() >= deadline) {
      return MakeRobotError(
          RobotError::kRejected,
          absl::StrCat("cannot become the robot's estop endpoint: its motors stayed on under "
                       "another estop configuration for ",
                       absl::FormatDuration(config.command_timeout),
                       " (power it off, or run with --estop_mode external)"));
    }
    absl::SleepFor(config.poll_period * 5);
  }
  if (response.active_config().endpoints_size() != 1) {
    return MakeRobotError(RobotError::kRejected,
                          "SetEstopConfig: the robot's new configuration is not this endpoint");
  }
  api::RegisterEstopEndpointRequest registration;
  registration.set_target_config_id(response.active_config().unique_id());
  registration.mutable_target_endpoint()->set_role(kPdbRooted);
  *registration.mutable_new_endpoint() = response.active_config().endpoints(0);
  api::RegisterEstopEndpointResponse registered;
  if (absl::Status status =
          connection_->Call("estop", &api::EstopService::Stub::RegisterEstopEndpoint,
                            "RegisterEstopEndpoint", registration, &registered);
      !status.ok()) {
    return status;
  }
  if (registered.status() != api::RegisterEstopEndpointResponse::STATUS_SUCCESS) {
    return MakeRobotError(
        RobotError::kRejected,
        absl::StrCat("RegisterEstopEndpoint: ",
                     api::RegisterEstopEndpointResponse::Status_Name(registered.status())));
  }
  std::lock_guard<std::mutex> lock(mu_);
  endpoint_ = registered.new_endpoint();
  challenge_ = 0;
  return absl::OkStatus();
}

absl::Status EstopClient::BecomeEndpoint() {
  StopKeepAlive();
  bool known = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    known = !endpoint_.unique_id().empty();
  }
  absl::StatusOr<api::EstopCheckInResponse::Status> answer =
      known ? CheckIn(api::ESTOP_LEVEL_NONE)
            : absl::StatusOr<api::EstopCheckInResponse::Status>(
                  api::EstopCheckInResponse::STATUS_ENDPOINT_UNKNOWN);
  if (!answer.ok()) return answer.status();
  if (*answer == api::EstopCheckInResponse::STATUS_INCORRECT_CHALLENGE_RESPONSE)
    answer = CheckIn(api::ESTOP_LEVEL_NONE);
  if (!answer.ok()) return answer.status();
  if (*answer != api::EstopCheckInResponse::STATUS_OK) {
    if (absl::Status status = ReplaceConfiguration(); !status.ok()) return status;
    // As BD's endpoint: a first check-in at CUT seeds the challenge (its INCORRECT answer is
    // expected), then NONE allows motor power.
    answer = CheckIn(api::ESTOP_LEVEL_CUT);
    if (answer.ok()) answer = CheckIn(api::ESTOP_LEVEL_NONE);
    if (!answer.ok()) return answer.status();
    if (*answer != api::EstopCheckInResponse::STATUS_OK) {
      return MakeRobotError(
          RobotError::kRejected,
          absl::StrCat("EstopCheckIn: ", api::EstopCheckInResponse::Status_Name(*answer)));
    }
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    keeping_alive_ = true;
  }
  keep_alive_.Start(connection_->config().estop_timeout / 3, [this] { KeepAliveOnce(); });
  return absl::OkStatus();
}

void EstopClient::KeepAliveOnce() {
  absl::StatusOr<api::EstopCheckInResponse::Status> answer = CheckIn(api::ESTOP_LEVEL_NONE);
  // A lost reply leaves the robot's challenge unknown here; the next answer, incorrect, has it.
  if (answer.ok() && *answer == api::EstopCheckInResponse::STATUS_INCORRECT_CHALLENGE_RESPONSE)
    answer = CheckIn(api::ESTOP_LEVEL_NONE);
  std::string problem;
  if (!answer.ok()) {
    problem = std::string(answer.status().message());
  } else if (*answer == api::EstopCheckInResponse::STATUS_ENDPOINT_UNKNOWN) {
    problem = "the robot no longer knows this estop endpoint (rebooted, or its estop was "
              "configured by another client)";
  } else if (*answer != api::EstopCheckInResponse::STATUS_OK) {
    problem = api::EstopCheckInResponse::Status_Name(*answer);
  }
  if (problem.empty()) return;
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    first = keep_alive_problem_ != problem;
    keep_alive_problem_ = problem;
  }
  if (first) log::Warning("estop check-in failed", {{"error", problem}});
}

}  // namespace losae::spot
