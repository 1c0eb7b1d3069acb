// The Spot API client: Robot over one small client per Spot service (SPOT_API.md §17), all
// sharing one connection's channels, token and call decorator.
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "bosdyn/api/image.pb.h"
#include "common/spot_client/command_clients.h"
#include "common/spot_client/estop_client.h"
#include "common/spot_client/graph_nav_client.h"
#include "common/spot_client/robot.h"
#include "common/spot_client/robot_error.h"
#include "common/spot_client/sensing_clients.h"
#include "common/spot_client/session_clients.h"
#include "common/spot_client/spot_connection.h"

namespace losae::spot {

namespace api = bosdyn::api;
using geometry::Se3;

absl::Status RobotConfig::Validate() const {
  if (address.empty()) return absl::InvalidArgumentError("robot address must be set (HOST:PORT)");
  if (username.empty()) {
    return absl::InvalidArgumentError(
        "robot username must be set (LOSAE_ROBOT_USERNAME or --robot_username)");
  }
  if (tls && root_ca_path.empty()) {
    return absl::InvalidArgumentError("TLS needs the robot's root CA (--robot_ca)");
  }
  if (rpc_timeout <= absl::ZeroDuration() || poll_period <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("timeouts must be positive");
  }
  return ValidateEstopTimeout(estop_timeout);
}

absl::Status ValidateEstopTimeout(absl::Duration timeout) {
  // The robot's firmware bounds the PDB_rooted endpoint's timeout (BD's estop_service.md); below
  // a second, a check-in every third of it would not survive a slow link.
  if (timeout < absl::Seconds(1) || timeout > absl::Seconds(65530)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "estop timeout must be within 1s .. 65530s, not ", absl::FormatDuration(timeout)));
  }
  return absl::OkStatus();
}

absl::StatusOr<RobotConfig::EstopMode> ParseEstopMode(const std::string& text) {
  if (text == "own") return RobotConfig::EstopMode::kOwn;
  if (text == "external") return RobotConfig::EstopMode::kExternal;
  return absl::InvalidArgumentError(
      absl::StrCat("estop mode must be own or external, not \"", text, "\""));
}

const char* EstopModeName(RobotConfig::EstopMode mode) {
  return mode == RobotConfig::EstopMode::kOwn ? "own" : "external";
}

geometry::Se3 MapFromOdom(const RobotStatus& status) {
  const Pose2& map = status.map_pose;
  const Pose2& odom = status.odom_pose;
  return Se3::FromYaw(map.x, map.y, 0, map.yaw) *
         Se3::FromYaw(odom.x, odom.y, 0, odom.yaw).Inverse();
}

absl::Status LoadRobotCredentials(const std::string& password_file, RobotConfig* config) {
  if (const char* user = std::getenv("LOSAE_ROBOT_USERNAME");
      user != nullptr && config->username.empty()) {
    config->username = user;
  }
  if (!password_file.empty()) {
    std::ifstream in(password_file);
    std::string line;
    if (!in || !std::getline(in, line)) {
      return absl::NotFoundError(
          absl::StrCat("cannot read the robot password file ", password_file));
    }
    config->password = std::string(absl::StripAsciiWhitespace(line));
  } else if (const char* password = std::getenv("LOSAE_ROBOT_PASSWORD");
             password != nullptr && config->password.empty()) {
    config->password = password;
  }
  return absl::OkStatus();
}

namespace {

// The robot as one object over the per-service clients. Connect() may be called again (it starts
// the session over); every motion error is checked against the estop so that an estop reads as
// one, whatever the command's own status says.
class GrpcRobot final : public Robot {
 public:
  explicit GrpcRobot(RobotConfig config) : config_(std::move(config)) {}
  ~GrpcRobot() override { StopBackground(); }

  absl::Status Connect() override {
    if (connection_ == nullptr) {
      absl::StatusOr<std::unique_ptr<SpotConnection>> opened = SpotConnection::Open(config_);
      if (!opened.ok()) return opened.status();
      connection_ = *std::move(opened);
      auth_ = std::make_unique<AuthClient>(connection_.get());
      time_ = std::make_unique<TimeSyncClient>(connection_.get());
      lease_ = std::make_unique<LeaseClient>(connection_.get());
      graph_nav_ = std::make_unique<GraphNavClient>(connection_.get(), lease_.get(), time_.get());
      power_ = std::make_unique<PowerClient>(connection_.get(), lease_.get());
      command_ = std::make_unique<RobotCommandClient>(connection_.get(), lease_.get(), time_.get());
      manipulation_ = std::make_unique<ManipulationClient>(connection_.get(), lease_.get());
      image_ = std::make_unique<ImageClient>(connection_.get());
      state_ = std::make_unique<RobotStateClient>(connection_.get());
      estop_ = std::make_unique<EstopClient>(connection_.get());
    }
    StopBackground();
    if (absl::Status status = auth_->Authenticate(); !status.ok()) return status;
    if (absl::Status status = connection_->SyncDirectory(); !status.ok()) return status;
    if (absl::Status status = time_->Sync(); !status.ok()) return status;
    if (absl::Status status = lease_->Acquire(); !status.ok()) return status;
    if (config_.estop_mode == RobotConfig::EstopMode::kOwn) {
      if (absl::Status status = estop_->BecomeEndpoint(); !status.ok()) return status;
    }
    auth_->StartRefreshing();
    time_->StartResyncing();
    absl::StatusOr<RobotStateClient::State> state = state_->Get();
    if (!state.ok()) return state.status();
    const Pose2& odom = state->odom_pose;
    return graph_nav_->EnsureLocalized(Se3::FromYaw(odom.x, odom.y, 0, odom.yaw));
  }

  absl::Status Reacquire() override {
    if (connection_ == nullptr) return Connect();
    absl::Status status = lease_->Acquire();
    if (IsRobotError(status, RobotError::kUnauthenticated)) {
      if (absl::Status again = auth_->Authenticate(); !again.ok()) return again;
      status = lease_->Acquire();
    }
    return status;
  }

  absl::Status Relocalize() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    absl::StatusOr<RobotStateClient::State> state = state_->Get();
    if (!state.ok()) return state.status();
    const Pose2& odom = state->odom_pose;
    return graph_nav_->EnsureLocalized(Se3::FromYaw(odom.x, odom.y, 0, odom.yaw));
  }

  absl::Status PowerOnAndStand() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    if (absl::Status status = estop_->CheckNotStopped(); !status.ok()) return status;
    if (absl::Status status = power_->RequestMotorsOn(); !status.ok())
      return WithEstopCause(status);
    absl::Status on = PollUntil(
        [&]() -> absl::StatusOr<bool> {
          absl::StatusOr<RobotStateClient::State> state = state_->Get();
          if (!state.ok()) return state.status();
          return state->motors_on;
        },
        config_.command_timeout, config_.poll_period, "motor power on");
    if (!on.ok()) return WithEstopCause(on);
    return WithEstopCause(command_->Stand());
  }

  absl::Status NavigateTo(const std::string& waypoint_id,
                          const std::function<void(const NavigationProgress&)>& progress) override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    return WithEstopCause(graph_nav_->NavigateTo(waypoint_id, progress));
  }

  absl::Status WalkTo(const Pose2& goal) override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    return WithEstopCause(command_->WalkTo(goal));
  }

  absl::StatusOr<RobotStatus> Status() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    absl::StatusOr<RobotStateClient::State> state = state_->Get();
    if (!state.ok()) return state.status();
    absl::StatusOr<GraphNavClient::Localization> localization = graph_nav_->GetLocalization();
    if (!localization.ok()) return localization.status();
    RobotStatus status;
    status.motors_on = state->motors_on;
    status.odom_pose = state->odom_pose;
    status.holding_item = state->holding_item;
    status.arm_stowed = state->arm_stowed;
    status.waypoint_id = localization->waypoint_id;
    status.localized = !localization->waypoint_id.empty() && localization->seed_T_body.has_value();
    if (localization->seed_T_body.has_value()) {
      const Se3& seed_T_body = *localization->seed_T_body;
      status.map_pose = {seed_T_body.t.x, seed_T_body.t.y, seed_T_body.Yaw()};
    }
    if (localization->odom_T_body.has_value()) {
      const Se3& odom_T_body = *localization->odom_T_body;
      status.odom_pose = {odom_T_body.t.x, odom_T_body.t.y, odom_T_body.Yaw()};
    }
    absl::StatusOr<EstopState> estop = estop_->State();
    if (!estop.ok()) return estop.status();
    status.estop = *std::move(estop);
    status.estop.mode = EstopModeName(config_.estop_mode);
    status.estopped = status.estop.stopped;
    status.lease_problem = std::string(lease_->Problem().message());
    return status;
  }

  absl::StatusOr<RobotMap> DownloadMap() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    return graph_nav_->DownloadMap();
  }

  absl::Status SetHandPose(const Se3& body_T_hand) override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    return WithEstopCause(command_->MoveHand(body_T_hand));
  }

  absl::StatusOr<CameraImage> Capture() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    absl::StatusOr<ImageClient::HandCapture> capture = image_->CaptureHand();
    if (!capture.ok()) return capture.status();
    std::lock_guard<std::mutex> lock(mu_);
    last_color_ = std::move(capture->color);
    return std::move(capture->image);
  }

  absl::Status GraspAtPixel(double u, double v) override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    api::ImageResponse color;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!last_color_.has_value()) {
        return absl::FailedPreconditionError("capture an image before grasping");
      }
      color = *last_color_;
    }
    return WithEstopCause(manipulation_->PickAtPixel(u, v, color));
  }

  absl::Status Stow() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    return WithEstopCause(command_->Stow());
  }

  absl::Status Carry() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    return WithEstopCause(command_->Carry());
  }

  absl::Status Release() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    return WithEstopCause(command_->OpenGripper());
  }

  absl::Status PowerOff() override {
    if (absl::Status status = Connected(); !status.ok()) return status;
    return WithEstopCause(command_->SafePowerOff());
  }

  absl::Status Disconnect() override {
    StopBackground();
    if (lease_ == nullptr) return absl::OkStatus();
    return lease_->Return();
  }

 private:
  absl::Status Connected() const {
    if (connection_ == nullptr) return absl::FailedPreconditionError("connect to the robot first");
    return absl::OkStatus();
  }

  // A command that failed because the motors were cut says so: a real robot answers an estop with
  // NOT_POWERED_ON, ROBOT_IMPAIRED or a failed feedback, never with "estop".
  absl::Status WithEstopCause(absl::Status status) {
    const std::optional<RobotError> kind = RobotErrorOf(status);
    if (!kind.has_value() || *kind == RobotError::kEstopped || *kind == RobotError::kLeaseLost ||
        *kind == RobotError::kUnavailable || *kind == RobotError::kUnauthenticated ||
        *kind == RobotError::kNoRoute) {
      return status;
    }
    absl::Status estop = estop_->CheckNotStopped();
    if (!IsRobotError(estop, RobotError::kEstopped)) return status;
    return MakeRobotError(RobotError::kEstopped,
                          absl::StrCat(estop.message(), ": ", status.message()));
  }

  void StopBackground() {
    if (auth_ != nullptr) auth_->StopRefreshing();
    if (time_ != nullptr) time_->StopResyncing();
    if (lease_ != nullptr) lease_->StopKeepAlive();
    // Without check-ins the robot cuts its motors at the estop timeout, as it should once this
    // client stops driving it.
    if (estop_ != nullptr) estop_->StopKeepAlive();
  }

  const RobotConfig config_;
  std::unique_ptr<SpotConnection> connection_;
  std::unique_ptr<AuthClient> auth_;
  std::unique_ptr<TimeSyncClient> time_;
  std::unique_ptr<LeaseClient> lease_;
  std::unique_ptr<GraphNavClient> graph_nav_;
  std::unique_ptr<PowerClient> power_;
  std::unique_ptr<RobotCommandClient> command_;
  std::unique_ptr<ManipulationClient> manipulation_;
  std::unique_ptr<ImageClient> image_;
  std::unique_ptr<RobotStateClient> state_;
  std::unique_ptr<EstopClient> estop_;
  std::mutex mu_;
  std::optional<api::ImageResponse> last_color_;
};

}  // namespace

std::unique_ptr<Robot> MakeGrpcRobot(RobotConfig config) {
  return std::make_unique<GrpcRobot>(std::move(config));
}

}  // namespace losae::spot
