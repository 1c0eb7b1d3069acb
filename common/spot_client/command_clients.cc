#include "common/spot_client/command_clients.h"

#include "bosdyn/api/manipulation_api.grpc.pb.h"
#include "bosdyn/api/power.grpc.pb.h"
#include "bosdyn/api/robot_command.grpc.pb.h"
#include "common/spot_client/pose_proto.h"

namespace losae::spot {

namespace api = bosdyn::api;
using google::protobuf::util::TimeUtil;

absl::Status PowerClient::RequestMotorsOn() {
  api::PowerCommandRequest request;
  *request.mutable_lease() = lease_->Lease();
  request.set_request(api::PowerCommandRequest::REQUEST_ON_MOTORS);
  api::PowerCommandResponse response;
  if (absl::Status status = connection_->Call("power", &api::PowerService::Stub::PowerCommand,
                                              "PowerCommand", request, &response);
      !status.ok()) {
    return status;
  }
  if (absl::Status lease = lease_->CheckUse(response.lease_use_result()); !lease.ok()) return lease;
  return FromPowerCommand(response.status());
}

absl::Status RobotCommandClient::Run(
    const api::RobotCommand& command, const char* what,
    const std::function<bool(const api::RobotCommandFeedback&)>& done) {
  if (absl::Status lost = lease_->Problem(); !lost.ok()) return lost;
  api::RobotCommandRequest request;
  *request.mutable_lease() = lease_->Lease();
  *request.mutable_command() = command;
  request.set_clock_identifier(time_->ClockIdentifier());
  api::RobotCommandResponse response;
  if (absl::Status status =
          connection_->Call("robot-command", &api::RobotCommandService::Stub::RobotCommand,
                            "RobotCommand", request, &response);
      !status.ok()) {
    return status;
  }
  if (absl::Status lease = lease_->CheckUse(response.lease_use_result()); !lease.ok()) return lease;
  if (absl::Status status = FromRobotCommand(response); !status.ok()) return status;
  const RobotConfig& config = connection_->config();
  return PollUntil(
      [&]() -> absl::StatusOr<bool> {
        api::RobotCommandFeedbackRequest feedback_request;
        feedback_request.set_robot_command_id(response.robot_command_id());
        api::RobotCommandFeedbackResponse feedback;
        if (absl::Status status = connection_->Call(
                "robot-command", &api::RobotCommandService::Stub::RobotCommandFeedback,
                "RobotCommandFeedback", feedback_request, &feedback);
            !status.ok()) {
          return status;
        }
        const api::RobotCommandFeedback& f = feedback.feedback();
        if (done(f)) return true;
        const auto& synced = f.synchronized_feedback();
        if (absl::Status s =
                FromCommandFeedbackStatus(synced.mobility_command_feedback().status(), what);
            !s.ok()) {
          return s;
        }
        if (absl::Status s =
                FromCommandFeedbackStatus(synced.arm_command_feedback().status(), what);
            !s.ok()) {
          return s;
        }
        if (absl::Status s =
                FromCommandFeedbackStatus(synced.gripper_command_feedback().status(), what);
            !s.ok()) {
          return s;
        }
        return false;
      },
      config.command_timeout, config.poll_period, what);
}

absl::Status RobotCommandClient::Stand() {
  api::RobotCommand command;
  command.mutable_synchronized_command()->mutable_mobility_command()->mutable_stand_request();
  return Run(command, "stand", [](const api::RobotCommandFeedback& f) {
    return f.synchronized_feedback().mobility_command_feedback().stand_feedback().status() ==
           api::StandCommand::Feedback::STATUS_IS_STANDING;
  });
}

absl::Status RobotCommandClient::WalkTo(const Pose2& goal) {
  api::RobotCommand command;
  auto* se2 = command.mutable_synchronized_command()
                  ->mutable_mobility_command()
                  ->mutable_se2_trajectory_request();
  se2->set_se2_frame_name("odom");
  *se2->mutable_end_time() = time_->RobotTime(absl::Now() + connection_->config().command_timeout);
  auto* point = se2->mutable_trajectory()->add_points();
  point->mutable_pose()->mutable_position()->set_x(goal.x);
  point->mutable_pose()->mutable_position()->set_y(goal.y);
  point->mutable_pose()->set_angle(goal.yaw);
  return Run(command, "walk", [](const api::RobotCommandFeedback& f) {
    return f.synchronized_feedback()
               .mobility_command_feedback()
               .se2_trajectory_feedback()
               .status() == api::SE2TrajectoryCommand::Feedback::STATUS_AT_GOAL;
  });
}

absl::Status RobotCommandClient::MoveHand(const geometry::Se3& body_T_hand) {
  api::RobotCommand command;
  auto* cartesian = command.mutable_synchronized_command()
                        ->mutable_arm_command()
                        ->mutable_arm_cartesian_command();
  cartesian->set_root_frame_name("body");
  auto* point = cartesian->mutable_pose_trajectory_in_task()->add_points();
  PoseToProto(body_T_hand, point->mutable_pose());
  *point->mutable_time_since_reference() = TimeUtil::MillisecondsToDuration(1000);
  return Run(command, "move the hand", [](const api::RobotCommandFeedback& f) {
    return f.synchronized_feedback().arm_command_feedback().arm_cartesian_feedback().status() ==
           api::ArmCartesianCommand::Feedback::STATUS_TRAJECTORY_COMPLETE;
  });
}

absl::Status RobotCommandClient::NamedArmPosition(api::NamedArmPositionsCommand::Positions position,
                                                  const char* what) {
  api::RobotCommand command;
  command.mutable_synchronized_command()
      ->mutable_arm_command()
      ->mutable_named_arm_position_command()
      ->set_position(position);
  bool stalled = false;
  absl::Status status = Run(command, what, [&](const api::RobotCommandFeedback& f) {
    const auto named =
        f.synchronized_feedback().arm_command_feedback().named_arm_position_feedback().status();
    stalled = named == api::NamedArmPositionsCommand::Feedback::STATUS_STALLED_HOLDING_ITEM;
    return stalled || named == api::NamedArmPositionsCommand::Feedback::STATUS_COMPLETE;
  });
  if (status.ok() && stalled) {
    return MakeRobotError(RobotError::kRejected,
                          absl::StrCat(what,
                                       ": STATUS_STALLED_HOLDING_ITEM (the gripper holds "
                                       "something: carry it instead)"));
  }
  return status;
}

absl::Status RobotCommandClient::Stow() {
  return NamedArmPosition(api::NamedArmPositionsCommand::POSITIONS_STOW, "stow");
}

absl::Status RobotCommandClient::Carry() {
  return NamedArmPosition(api::NamedArmPositionsCommand::POSITIONS_CARRY, "carry");
}

absl::Status RobotCommandClient::OpenGripper() {
  api::RobotCommand command;
  auto* claw = command.mutable_synchronized_command()
                   ->mutable_gripper_command()
                   ->mutable_claw_gripper_command();
  claw->mutable_trajectory()->add_points()->set_point(-1.5708);  // BD's open angle
  return Run(command, "open the gripper", [](const api::RobotCommandFeedback& f) {
    return f.synchronized_feedback().gripper_command_feedback().claw_gripper_feedback().status() ==
           api::ClawGripperCommand::Feedback::STATUS_AT_GOAL;
  });
}

absl::Status RobotCommandClient::SafePowerOff() {
  api::RobotCommand command;
  command.mutable_full_body_command()->mutable_safe_power_off_request();
  return Run(command, "power off", [](const api::RobotCommandFeedback& f) {
    return f.full_body_feedback().safe_power_off_feedback().status() ==
           api::SafePowerOffCommand::Feedback::STATUS_POWERED_OFF;
  });
}

absl::Status ManipulationClient::PickAtPixel(double u, double v, const api::ImageResponse& image) {
  api::ManipulationApiRequest request;
  *request.mutable_lease() = lease_->Lease();
  auto* pick = request.mutable_pick_object_in_image();
  pick->mutable_pixel_xy()->set_x(u);
  pick->mutable_pixel_xy()->set_y(v);
  *pick->mutable_transforms_snapshot_for_camera() = image.shot().transforms_snapshot();
  pick->set_frame_name_image_sensor(image.shot().frame_name_image_sensor());
  *pick->mutable_camera_model() = image.source().pinhole();
  // As BD's fetch tutorial: the grasp may move along the object's surface (normal constraint),
  // palm-to-fingertip mid-way for tool handles.
  api::GraspParams* params = pick->mutable_grasp_params();
  params->set_grasp_palm_to_fingertip(0.5F);
  params->set_position_constraint(api::GRASP_POSITION_CONSTRAINT_NORMAL);
  api::ManipulationApiResponse response;
  if (absl::Status status =
          connection_->Call("manipulation", &api::ManipulationApiService::Stub::ManipulationApi,
                            "ManipulationApi", request, &response);
      !status.ok()) {
    return status;
  }
  if (absl::Status lease = lease_->CheckUse(response.lease_use_result()); !lease.ok()) return lease;
  absl::Status outcome;
  const RobotConfig& config = connection_->config();
  absl::Status polled = PollUntil(
      [&]() -> absl::StatusOr<bool> {
        api::ManipulationApiFeedbackRequest feedback_request;
        feedback_request.set_manipulation_cmd_id(response.manipulation_cmd_id());
        api::ManipulationApiFeedbackResponse feedback;
        if (absl::Status status = connection_->Call(
                "manipulation", &api::ManipulationApiService::Stub::ManipulationApiFeedback,
                "ManipulationApiFeedback", feedback_request, &feedback);
            !status.ok()) {
          return status;
        }
        std::optional<absl::Status> done = FromManipulationState(feedback.current_state());
        if (!done.has_value()) return false;
        outcome = *done;
        return true;
      },
      config.command_timeout, config.poll_period, "grasp");
  return polled.ok() ? outcome : polled;
}

}  // namespace losae::spot
