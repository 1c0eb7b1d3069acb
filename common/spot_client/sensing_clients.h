// The Spot clients that only read and take no lease: image (the hand camera's RGB-D), robot state
// (power, odometry). The estop has its own client (estop_client.h). Internal to common/spot_client.
#ifndef LOSAE_COMMON_SPOT_CLIENT_SENSING_CLIENTS_H_
#define LOSAE_COMMON_SPOT_CLIENT_SENSING_CLIENTS_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bosdyn/api/image.pb.h"
#include "common/spot_client/responses.h"
#include "common/spot_client/robot.h"
#include "common/spot_client/spot_connection.h"

namespace losae::spot {

class ImageClient {
 public:
  explicit ImageClient(SpotConnection* connection) : connection_(connection) {}
  using HandCapture = spot::HandCapture;
  absl::StatusOr<HandCapture> CaptureHand();

 private:
  SpotConnection* connection_;
};

class RobotStateClient {
 public:
  explicit RobotStateClient(SpotConnection* connection) : connection_(connection) {}
  struct State {
    bool motors_on = false;
    Pose2 odom_pose;
    bool holding_item = false;
    bool arm_stowed = true;
  };
  absl::StatusOr<State> Get();

 private:
  SpotConnection* connection_;
};

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_SENSING_CLIENTS_H_
