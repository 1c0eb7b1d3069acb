// The Spot clients that move the robot and so carry the lease: power, robot command (stand, walk,
// arm, stow, power off) and manipulation (grasp). Internal to common/spot_client.
#ifndef LOSAE_COMMON_SPOT_CLIENT_COMMAND_CLIENTS_H_
#define LOSAE_COMMON_SPOT_CLIENT_COMMAND_CLIENTS_H_

#include <functional>

#include "absl/status/status.h"
#include "bosdyn/api/image.pb.h"
#include "bosdyn/api/robot_command.pb.h"
#include "common/geometry/se3.h"
#include "common/spot_client/robot.h"
#include "common/spot_client/session_clients.h"
#include "common/spot_client/spot_connection.h"

namespace losae::spot {

class PowerClient {
 public:
  PowerClient(SpotConnection* connection, LeaseClient* lease)
      : connection_(connection), lease_(lease) {}
  // Asks for motor power; the caller waits for the robot state to say it is on.
  absl::Status RequestMotorsOn();

 private:
  SpotConnection* connection_;
  LeaseClient* lease_;
};

class RobotCommandClient {
 public:
  RobotCommandClient(SpotConnection* connection, LeaseClient* lease, TimeSyncClient* time)
      : connection_(connection), lease_(lease), time_(time) {}

  absl::Status Stand();
  absl::Status WalkTo(const Pose2& goal_in_odom);
  absl::Status MoveHand(const geometry::Se3& body_T_hand);
  absl::Status Stow();
  absl::Status Carry();
  // The claw fully open (BD's claw_gripper_open_command).
  absl::Status OpenGripper();
  absl::Status SafePowerOff();

 private:
  // Sends the command and polls its feedback until `done`, a failed feedback status, or the
  // command timeout.
  absl::Status Run(const bosdyn::api::RobotCommand& command, const char* what,
                   const std::function<bool(const bosdyn::api::RobotCommandFeedback&)>& done);
  absl::Status NamedArmPosition(bosdyn::api::NamedArmPositionsCommand::Positions position,
                                const char* what);

  SpotConnection* connection_;
  LeaseClient* lease_;
  TimeSyncClient* time_;
};

class ManipulationClient {
 public:
  ManipulationClient(SpotConnection* connection, LeaseClient* lease)
      : connection_(connection), lease_(lease) {}
  // Grasps what pixel (u, v) of `image` shows, and waits for the outcome.
  absl::Status PickAtPixel(double u, double v, const bosdyn::api::ImageResponse& image);

 private:
  SpotConnection* connection_;
  LeaseClient* lease_;
};

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_COMMAND_CLIENTS_H_
