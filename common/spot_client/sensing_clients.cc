#include "common/spot_client/sensing_clients.h"

#include <cstring>

#include "bosdyn/api/estop.grpc.pb.h"
#include "bosdyn/api/image.grpc.pb.h"
#include "bosdyn/api/robot_state.grpc.pb.h"
#include "common/spot_client/pose_proto.h"

namespace losae::spot {

namespace api = bosdyn::api;
using geometry::Se3;
using google::protobuf::util::TimeUtil;

namespace {

constexpr char kColorSource[] = "hand_color_image";
constexpr char kDepthSource[] = "hand_depth_in_hand_color_frame";

}  // namespace

absl::StatusOr<ImageClient::HandCapture> ImageClient::CaptureHand() {
  api::GetImageRequest request;
  for (const char* source : {kColorSource, kDepthSource}) {
    api::ImageRequest* wanted = request.add_image_requests();
    wanted->set_image_source_name(source);
    wanted->set_image_format(api::Image::FORMAT_RAW);
    wanted->set_pixel_format(std::strcmp(source, kDepthSource) == 0
                                 ? api::Image::PIXEL_FORMAT_DEPTH_U16
                                 : api::Image::PIXEL_FORMAT_RGB_U8);
  }
  api::GetImageResponse response;
  if (absl::Status status = connection_->Call("image", &api::ImageService::Stub::GetImage,
                                              "GetImage", request, &response);
      !status.ok()) {
    return status;
  }
  if (response.image_responses_size() != 2) return absl::DataLossError("expected two images");
  HandCapture capture;
  CameraImage& image = capture.image;
  for (const api::ImageResponse& r : response.image_responses()) {
    if (r.status() != api::ImageResponse::STATUS_OK) {
      return MakeRobotError(RobotError::kUnavailable,
                            absl::StrCat("image ", r.source().name(), ": ",
                                         api::ImageResponse::Status_Name(r.status())));
    }
    const api::Image& data = r.shot().image();
    const size_t pixels = static_cast<size_t>(data.cols()) * static_cast<size_t>(data.rows());
    if (r.source().name() == kDepthSource) {
      if (data.format() != api::Image::FORMAT_RAW || data.data().size() != pixels * 2) {
        return absl::DataLossError("depth image has an unexpected size or format");
      }
      image.depth_mm.resize(pixels);
      if (r.source().depth_scale() > 0) image.depth_scale = r.source().depth_scale();
      std::memcpy(image.depth_mm.data(), data.data().data(), pixels * 2);
    } else {
      if (data.format() != api::Image::FORMAT_RAW || data.data().size() != pixels * 3) {
        return absl::DataLossError("colour image has an unexpected size or format");
      }
      image.width = data.cols();
      image.height = data.rows();
      image.rgb.assign(data.data().begin(), data.data().end());
      const auto& intrinsics = r.source().pinhole().intrinsics();
      image.fx = intrinsics.focal_length().x();
      image.fy = intrinsics.focal_length().y();
      image.cx = intrinsics.principal_point().x();
      image.cy = intrinsics.principal_point().y();
      absl::StatusOr<Se3> odom_T_camera = FrameTreeTransform(r.shot().transforms_snapshot(), "odom",
                                                             r.shot().frame_name_image_sensor());
      if (!odom_T_camera.ok()) return odom_T_camera.status();
      image.odom_T_camera = *odom_T_camera;
      image.time =
          absl::FromUnixNanos(TimeUtil::TimestampToNanoseconds(r.shot().acquisition_time()));
      capture.color = r;
    }
  }
  return capture;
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

absl::Status EstopClient::CheckNotStopped() {
  api::GetEstopSystemStatusResponse response;
  if (absl::Status status =
          connection_->Call("estop", &api::EstopService::Stub::GetEstopSystemStatus,
                            "GetEstopSystemStatus", api::GetEstopSystemStatusRequest(), &response);
      !status.ok()) {
    return status;
  }
  if (response.status().stop_level() == api::ESTOP_LEVEL_NONE) return absl::OkStatus();
  return MakeRobotError(
      RobotError::kEstopped,
      absl::StrCat("the robot is estopped (",
                   api::EstopStopLevel_Name(response.status().stop_level()),
                   response.status().stop_level_details().empty()
                       ? ""
                       : absl::StrCat(": ", response.status().stop_level_details()),
                   ")"));
}

}  // namespace losae::spot
