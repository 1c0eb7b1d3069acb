#include "common/spot_client/sensing_clients.h"

#include <cstring>

#include "bosdyn/api/image.grpc.pb.h"
#include "bosdyn/api/robot_state.grpc.pb.h"
#include "common/spot_client/pose_proto.h"
#include "common/spot_client/responses.h"

namespace losae::spot {

namespace api = bosdyn::api;
using geometry::Se3;

absl::StatusOr<ImageClient::HandCapture> ImageClient::CaptureHand() {
  api::GetImageRequest request;
  for (const char* source : {kHandColorSource, kHandDepthSource}) {
    api::ImageRequest* wanted = request.add_image_requests();
    wanted->set_image_source_name(source);
    wanted->set_image_format(api::Image::FORMAT_RAW);
    wanted->set_pixel_format(std::strcmp(source, kHandDepthSource) == 0
                                 ? api::Image::PIXEL_FORMAT_DEPTH_U16
                                 : api::Image::PIXEL_FORMAT_RGB_U8);
  }
  api::GetImageResponse response;
  if (absl::Status status = connection_->Call("image", &api::ImageService::Stub::GetImage,
                                              "GetImage", request, &response);
      !status.ok()) {
    return status;
  }
  return HandCaptureFromResponse(response);
}

absl::StatusOr<RobotStateClient::State> RobotStateClient::Get() {
  api::RobotStateResponse response;
  if (absl::Status status =
          connection_->Call("robot-state", &api::RobotStateService::Stub::GetRobotState,
                            "GetRobotState", api::RobotStateRequest(), &response);
      !status.ok()) {
    return status;
  }
  State state;
  state.motors_on = response.robot_state().power_state().motor_power_state() ==
                    api::PowerState::MOTOR_POWER_STATE_ON;
  absl::StatusOr<Se3> odom_T_body = FrameTreeTransform(
      response.robot_state().kinematic_state().transforms_snapshot(), "odom", "body");
  if (odom_T_body.ok()) state.odom_pose = {odom_T_body->t.x, odom_T_body->t.y, odom_T_body->Yaw()};
  const api::ManipulatorState& arm = response.robot_state().manipulator_state();
  state.holding_item = arm.is_gripper_holding_item();
  state.arm_stowed = arm.stow_state() != api::ManipulatorState::STOWSTATE_DEPLOYED;
  return state;
}

}  // namespace losae::spot
