// BD's own SDK flows against the real losae-spot-sim, written as the SDK makes its calls
// (SPOT_API.md §7–§14: estop_nogui / EstopKeepAlive, power_on_motors, the arm-grasp example with a
// release and a stow, GraphNav navigation, time sync with a skewed robot clock, leases): the
// simulator must refuse and stop where a Spot does.
#include <cmath>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "bosdyn/api/image.grpc.pb.h"
#include "bosdyn/api/manipulation_api.grpc.pb.h"
#include "common/geometry/se3.h"
#include "gmock/gmock.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "losae/v1/sim_control.grpc.pb.h"
#include "opencv2/aruco.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "tests/spot/raw_spot_client.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/timing.h"

namespace losae::spot {
namespace {

namespace api = bosdyn::api;
namespace gn = bosdyn::api::graph_nav;
using ::testing::HasSubstr;

const std::string kWorld = std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json";

class SdkFlowsTest : public ::testing::Test {
 protected:
  void Start(const std::vector<std::string>& flags) {
    const std::string password_file = absl::StrCat(::testing::TempDir(), "/sdk_flow_password");
    std::ofstream(password_file) << "s3cret-robot-pass\n";
    std::vector<std::string> args = {"--world=" + kWorld, "--start=hs4", "--username=operator",
                                     "--password_file=" + password_file, "--sim_control"};
    args.insert(args.end(), flags.begin(), flags.end());
    absl::StatusOr<testing::RunningService> sim = testing::StartService(LOSAE_SPOT_SIM, args);
    ASSERT_TRUE(sim.ok()) << sim.status();
    sim_.emplace(*std::move(sim));
    control_ = v1::SimControl::NewStub(
        grpc::CreateChannel(sim_->address(), grpc::InsecureChannelCredentials()));
  }
  v1::GetGroundTruthResponse Truth() {
    grpc::ClientContext context;
    v1::GetGroundTruthResponse truth;
    EXPECT_TRUE(control_->GetGroundTruth(&context, {}, &truth).ok());
    return truth;
  }
  // Polls `done` every 20 ms for up to `limit`; how long it took, or nullopt.
  static std::optional<absl::Duration> Within(absl::Duration limit,
                                              const std::function<bool()>& done) {
    const absl::Time start = absl::Now();
    while (absl::Now() - start < limit) {
      if (done()) return absl::Now() - start;
      absl::SleepFor(absl::Milliseconds(20));
    }
    return std::nullopt;
  }

  std::optional<testing::RunningService> sim_;
  std::unique_ptr<v1::SimControl::Stub> control_;
};

TEST_F(SdkFlowsTest, PowerNeedsAnEstopKeptAliveAndIsCutWithinTheTimeoutWhenCheckInsStop) {
  Start({});
  RawSpotClient raw(sim_->address(), "estop_nogui");
  // No endpoint yet: refused, and the command's feedback says the same (not SUCCESS).
  EXPECT_EQ(raw.PowerOn(), std::make_pair(api::STATUS_ESTOPPED, api::STATUS_ESTOPPED));
  EXPECT_EQ(raw.EstopStatus().stop_level(), api::ESTOP_LEVEL_CUT);
  EXPECT_THAT(raw.EstopStatus().stop_level_details(), HasSubstr("no estop endpoint"));
  // force_simple_setup, then the keep-alive: power is allowed.
  const absl::Duration timeout = absl::Milliseconds(1500);
  ASSERT_EQ(raw.BecomeEstopEndpoint(timeout), api::EstopCheckInResponse::STATUS_OK);
  raw.StartEstopKeepAlive(timeout);
  EXPECT_EQ(raw.EstopStatus().stop_level(), api::ESTOP_LEVEL_NONE);
  ASSERT_EQ(raw.PowerOn(), std::make_pair(api::STATUS_SUCCESS, api::STATUS_SUCCESS));
  EXPECT_EQ(raw.State().power_state().motor_power_state(), api::PowerState::MOTOR_POWER_STATE_ON);
  // The configuration cannot change under running motors.
  RawSpotClient other(sim_->address(), "tablet", /*acquire_lease=*/false);
  EXPECT_EQ(other.BecomeEstopEndpoint(timeout), api::EstopCheckInResponse::STATUS_UNKNOWN);
  EXPECT_EQ(other.last_set_config_status(), api::SetEstopConfigResponse::STATUS_MOTORS_ON);
  // Several timeouts of keep-alive: still on.
  absl::SleepFor(absl::Seconds(2));
  EXPECT_EQ(raw.State().power_state().motor_power_state(), api::PowerState::MOTOR_POWER_STATE_ON);
  // The client goes quiet: the motors are cut within the timeout of its last check-in.
  const absl::Time last = raw.StopEstopKeepAlive();
  std::optional<absl::Duration> cut = Within(absl::Seconds(5), [&] {
    return raw.State().power_state().motor_power_state() ==
           api::PowerState::MOTOR_POWER_STATE_OFF;
  });
  ASSERT_TRUE(cut.has_value());
  const absl::Duration since_last = absl::Now() - last;
  EXPECT_LT(since_last, timeout + testing::Bound(absl::Milliseconds(500))) << since_last;
  EXPECT_GE(since_last, timeout - absl::Milliseconds(100)) << since_last;
  const api::EstopSystemStatus status = raw.EstopStatus();
  EXPECT_EQ(status.stop_level(), api::ESTOP_LEVEL_CUT);
  EXPECT_THAT(status.stop_level_details(), HasSubstr("missed its check-in"));
  ASSERT_EQ(status.endpoints_size(), 1);
  EXPECT_EQ(status.endpoints(0).endpoint().name(), "estop_nogui");
  EXPECT_EQ(raw.PowerOn().first, api::STATUS_ESTOPPED);
  // Checking in again (the same endpoint) allows power again.
  EXPECT_EQ(raw.CheckIn(api::ESTOP_LEVEL_NONE), api::EstopCheckInResponse::STATUS_OK);
  EXPECT_EQ(raw.PowerOn().first, api::STATUS_SUCCESS);
  // settle_then_cut / stop from the endpoint itself (the operator's button).
  EXPECT_EQ(raw.CheckIn(api::ESTOP_LEVEL_CUT), api::EstopCheckInResponse::STATUS_OK);
  EXPECT_EQ(raw.State().power_state().motor_power_state(), api::PowerState::MOTOR_POWER_STATE_OFF);
}

TEST_F(SdkFlowsTest, ANavigateToNotRenewedStopsWithinASecondWhetherPolledOrNot) {
  Start({"--time_scale=1"});
  RawSpotClient raw(sim_->address());
  raw.ReadyToWalk();
  const std::string clock = raw.SyncClock();
  EXPECT_EQ(raw.NavigateTo("ts2", clock, -absl::Milliseconds(10)).status(),
            gn::NavigateToResponse::STATUS_EXPIRED);
  const double odometer_before = Truth().odometer();
  const gn::NavigateToResponse started = raw.NavigateTo("ts2", clock, absl::Milliseconds(500));
  ASSERT_EQ(started.status(), gn::NavigateToResponse::STATUS_OK);
  // Neither renewed nor polled: the walk (of tens of metres) stops at 0.5 s, ~0.5 m on.
  absl::SleepFor(absl::Seconds(2));
  const double walked = Truth().odometer() - odometer_before;
  EXPECT_LT(walked, 1.0) << "stopped within 1 s of the start at 1 m/s";
  EXPECT_GT(walked, 0.2);
  absl::SleepFor(absl::Milliseconds(500));
  EXPECT_DOUBLE_EQ(Truth().odometer() - odometer_before, walked);  // and stays stopped
  EXPECT_EQ(raw.Feedback(started.command_id()).status(),
            gn::NavigationFeedbackResponse::STATUS_COMMAND_TIMED_OUT);
  // It cannot be renewed after it ended, nor can an id the robot never issued.
  EXPECT_EQ(raw.NavigateTo("ts2", clock, absl::Seconds(2), started.command_id()).status(),
            gn::NavigateToResponse::STATUS_UNRECOGNIZED_COMMAND);
  EXPECT_EQ(raw.NavigateTo("ts2", clock, absl::Seconds(2), 4242).status(),
            gn::NavigateToResponse::STATUS_UNRECOGNIZED_COMMAND);
  // A side step (SE2 trajectory) too stops at its end time once running.
  api::RobotCommand step;
  auto* se2 = step.mutable_synchronized_command()
                  ->mutable_mobility_command()
                  ->mutable_se2_trajectory_request();
  se2->set_se2_frame_name("vision");
  // Far off in the vision frame: far more than 0.5 s of walking.
  auto* point = se2->mutable_trajectory()->add_points();
  point->mutable_pose()->mutable_position()->set_x(1000);
  point->mutable_pose()->mutable_position()->set_y(1000);
  EXPECT_EQ(raw.Command(step).status(), api::RobotCommandResponse::STATUS_EXPIRED);  // no end time
  *se2->mutable_end_time() = RawSpotClient::RobotTime(absl::Now() + absl::Milliseconds(500),
                                                      absl::ZeroDuration());
  const double before_step = Truth().odometer();
  const api::RobotCommandResponse stepping = raw.Command(step);
  ASSERT_EQ(stepping.status(), api::RobotCommandResponse::STATUS_OK) << stepping.message();
  absl::SleepFor(absl::Seconds(2));
  EXPECT_LT(Truth().odometer() - before_step, 1.0);
  EXPECT_EQ(raw.CommandFeedback(stepping.robot_command_id())
                .synchronized_feedback()
                .mobility_command_feedback()
                .status(),
            api::RobotCommandFeedbackStatus::STATUS_COMMAND_TIMED_OUT);
}

TEST_F(SdkFlowsTest, ASlowClientClockIsCorrectedByTimeSync) {
  Start({"--time_scale=1", "--clock_skew_ms=4000"});
  RawSpotClient raw(sim_->address());
  raw.ReadyToWalk();
  absl::Duration skew;
  const std::string clock = raw.SyncClock(&skew);
  // The robot's clock is 4 s ahead of this one: the estimate says so, to a few ms.
  EXPECT_NEAR(absl::ToDoubleSeconds(skew), 4.0, 0.05);
  // Uncorrected, "2 s from now" is already past on the robot: BD's CommandExpiredError.
  EXPECT_EQ(raw.NavigateTo("ts2", clock, absl::Seconds(2)).status(),
            gn::NavigateToResponse::STATUS_EXPIRED);
  // Corrected, it runs.
  const gn::NavigateToResponse started =
      raw.NavigateTo("ts2", clock, absl::Seconds(2), 0, skew);
  EXPECT_EQ(started.status(), gn::NavigateToResponse::STATUS_OK);
}

// The pixel at the centre of marker `id` in a JPEG of the hand camera, if it shows.
std::optional<cv::Point2f> MarkerCentre(const api::ImageResponse& image, int id) {
  const std::string& data = image.shot().image().data();
  const cv::Mat bgr =
      cv::imdecode(std::vector<uint8_t>(data.begin(), data.end()), cv::IMREAD_COLOR);
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_250),
                           corners, ids);
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] != id) continue;
    cv::Point2f c(0, 0);
    for (const cv::Point2f& p : corners[i]) c += p * 0.25F;
    return c;
  }
  return std::nullopt;
}

// An arm pose in flat_body looking from `hand` at `target` (quaternion of yaw then pitch).
api::RobotCommand LookAt(geometry::Vec3 hand, geometry::Vec3 target) {
  const double yaw = std::atan2(target.y - hand.y, target.x - hand.x);
  const double pitch =
      std::atan2(hand.z - target.z, std::hypot(target.x - hand.x, target.y - hand.y));
  api::RobotCommand command;
  auto* cartesian =
      command.mutable_synchronized_command()->mutable_arm_command()->mutable_arm_cartesian_command();
  cartesian->set_root_frame_name("flat_body");
  auto* pose = cartesian->mutable_pose_trajectory_in_task()->add_points()->mutable_pose();
  pose->mutable_position()->set_x(hand.x);
  pose->mutable_position()->set_y(hand.y);
  pose->mutable_position()->set_z(hand.z);
  // q = qz(yaw) * qy(pitch): x along the look, pitched down.
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  const double cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  pose->mutable_rotation()->set_w(cy * cp);
  pose->mutable_rotation()->set_x(-sy * sp);
  pose->mutable_rotation()->set_y(cy * sp);
  pose->mutable_rotation()->set_z(sy * cp);
  return command;
}

api::RobotCommand Claw(double angle) {
  api::RobotCommand command;
  command.mutable_synchronized_command()
      ->mutable_gripper_command()
      ->mutable_claw_gripper_command()
      ->mutable_trajectory()
      ->add_points()
      ->set_point(angle);
  return command;
}

api::RobotCommand Stow() {
  api::RobotCommand command;
  command.mutable_synchronized_command()
      ->mutable_arm_command()
      ->mutable_named_arm_position_command()
      ->set_position(api::NamedArmPositionsCommand::POSITIONS_STOW);
  return command;
}

TEST_F(SdkFlowsTest, TheArmGraspExampleWithAReleaseAndAStow) {
  Start({});
  RawSpotClient raw(sim_->address(), "arm_grasp");
  raw.ReadyToWalk();
  (void)raw.SyncClock();
  // A bucket on the ground 0.9 m ahead of the body (the robot boots facing +x).
  const v1::GetGroundTruthResponse at_start = Truth();
  const double bx = at_start.robot_pose().position().x(), by = at_start.robot_pose().position().y();
  {
    grpc::ClientContext context;
    v1::PlaceObjectRequest place;
    place.set_label("bucket");
    place.set_waypoint_id("hs4");
    place.mutable_position()->set_x(bx + 0.9);
    place.mutable_position()->set_y(by);
    place.set_marker_id(77);
    v1::PlaceObjectResponse placed;
    ASSERT_TRUE(control_->PlaceObject(&context, place, &placed).ok());
  }
  // Stand and look at it in one synchronized command: each part has its own feedback.
  api::RobotCommand look = LookAt({0.55, 0, 0.6}, {0.9, 0, 0.1});
  look.mutable_synchronized_command()->mutable_mobility_command()->mutable_stand_request();
  const api::RobotCommandResponse looked = raw.Command(look);
  ASSERT_EQ(looked.status(), api::RobotCommandResponse::STATUS_OK) << looked.message();
  const api::RobotCommandFeedback look_feedback = raw.CommandFeedback(looked.robot_command_id());
  EXPECT_TRUE(look_feedback.synchronized_feedback().has_arm_command_feedback());
  EXPECT_TRUE(look_feedback.synchronized_feedback().has_mobility_command_feedback());
  EXPECT_TRUE(look_feedback.synchronized_feedback()
                  .mobility_command_feedback()
                  .has_stand_feedback());
  // The frames a Spot reports: flat_body and hand among them.
  const api::RobotState looking = raw.State();
  const auto& frames = looking.kinematic_state().transforms_snapshot().child_to_parent_edge_map();
  for (const char* frame : {"body", "flat_body", "odom", "vision", "hand"})
    EXPECT_TRUE(frames.contains(frame)) << frame;
  EXPECT_NEAR(frames.at("hand").parent_tform_child().position().x(), 0.55, 1e-9);
  // The image, the marker's pixel, and a pick with the image's own camera model and snapshot.
  auto images = api::ImageService::NewStub(raw.Channel("api.spot.robot"));
  api::GetImageRequest get;
  get.add_image_requests()->set_image_source_name("hand_color_image");
  api::GetImageResponse shot;
  {
    auto context = raw.Context();
    ASSERT_TRUE(images->GetImage(context.get(), get, &shot).ok());
  }
  ASSERT_EQ(shot.image_responses_size(), 1);
  std::optional<cv::Point2f> pixel = MarkerCentre(shot.image_responses(0), 77);
  ASSERT_TRUE(pixel.has_value());
  auto manipulation = api::ManipulationApiService::NewStub(raw.Channel("manipulation.spot.robot"));
  api::ManipulationApiRequest pick;
  *pick.mutable_lease() = raw.lease();
  auto* in_image = pick.mutable_pick_object_in_image();
  in_image->mutable_pixel_xy()->set_x(pixel->x);
  in_image->mutable_pixel_xy()->set_y(pixel->y);
  *in_image->mutable_transforms_snapshot_for_camera() =
      shot.image_responses(0).shot().transforms_snapshot();
  in_image->set_frame_name_image_sensor(shot.image_responses(0).shot().frame_name_image_sensor());
  *in_image->mutable_camera_model() = shot.image_responses(0).source().pinhole();
  api::ManipulationApiResponse picking;
  {
    auto context = raw.Context();
    ASSERT_TRUE(manipulation->ManipulationApi(context.get(), pick, &picking).ok());
  }
  api::ManipulationApiFeedbackRequest ask;
  ask.set_manipulation_cmd_id(picking.manipulation_cmd_id());
  api::ManipulationApiFeedbackResponse picked;
  {
    auto context = raw.Context();
    ASSERT_TRUE(manipulation->ManipulationApiFeedback(context.get(), ask, &picked).ok());
  }
  ASSERT_EQ(picked.current_state(), api::MANIP_STATE_GRASP_SUCCEEDED);
  EXPECT_TRUE(raw.State().manipulator_state().is_gripper_holding_item());
  // Stowing while holding stalls, as on the robot.
  const api::RobotCommandResponse stalled = raw.Command(Stow());
  EXPECT_EQ(raw.CommandFeedback(stalled.robot_command_id())
                .synchronized_feedback()
                .arm_command_feedback()
                .named_arm_position_feedback()
                .status(),
            api::NamedArmPositionsCommand::Feedback::STATUS_STALLED_HOLDING_ITEM);
  // Closing on the bucket: it holds it with force. Then an arm move and an open claw together:
  // both parts answer, and the bucket drops below the hand.
  const api::RobotCommandResponse squeeze = raw.Command(Claw(0));
  EXPECT_EQ(raw.CommandFeedback(squeeze.robot_command_id())
                .synchronized_feedback()
                .gripper_command_feedback()
                .claw_gripper_feedback()
                .status(),
            api::ClawGripperCommand::Feedback::STATUS_APPLYING_FORCE);
  api::RobotCommand put_down = LookAt({0.7, 0.2, 0.3}, {1.2, 0.2, 0});
  *put_down.mutable_synchronized_command()->mutable_gripper_command() =
      Claw(-1.5708).synchronized_command().gripper_command();
  const api::RobotCommandResponse released = raw.Command(put_down);
  ASSERT_EQ(released.status(), api::RobotCommandResponse::STATUS_OK) << released.message();
  const api::RobotCommandFeedback release_feedback =
      raw.CommandFeedback(released.robot_command_id());
  EXPECT_TRUE(release_feedback.synchronized_feedback().has_arm_command_feedback());
  EXPECT_EQ(release_feedback.synchronized_feedback()
                .gripper_command_feedback()
                .claw_gripper_feedback()
                .status(),
            api::ClawGripperCommand::Feedback::STATUS_AT_GOAL);
  const api::RobotState after = raw.State();
  EXPECT_FALSE(after.manipulator_state().is_gripper_holding_item());
  EXPECT_NEAR(after.manipulator_state().gripper_open_percentage(), 100, 1e-6);
  const v1::GetGroundTruthResponse truth = Truth();
  EXPECT_EQ(truth.held_object(), "");
  const v1::SimObject& bucket = truth.objects(truth.objects_size() - 1);
  ASSERT_EQ(bucket.label(), "bucket");
  EXPECT_NEAR(bucket.position().x(), bx + 0.7, 0.05);
  EXPECT_NEAR(bucket.position().y(), by + 0.2, 0.05);
  EXPECT_EQ(bucket.position().z(), 0);
  // Empty-handed, the stow completes; a synchronized mobility stop answers as one.
  const api::RobotCommandResponse stowed = raw.Command(Stow());
  EXPECT_EQ(raw.CommandFeedback(stowed.robot_command_id())
                .synchronized_feedback()
                .arm_command_feedback()
                .named_arm_position_feedback()
                .status(),
            api::NamedArmPositionsCommand::Feedback::STATUS_COMPLETE);
  api::RobotCommand stop;
  stop.mutable_synchronized_command()->mutable_mobility_command()->mutable_stop_request();
  const api::RobotCommandFeedback stop_feedback =
      raw.CommandFeedback(raw.Command(stop).robot_command_id());
  EXPECT_TRUE(stop_feedback.has_synchronized_feedback());
  EXPECT_TRUE(stop_feedback.synchronized_feedback().mobility_command_feedback().has_stop_feedback());
  // Safe power off.
  api::RobotCommand off;
  off.mutable_full_body_command()->mutable_safe_power_off_request();
  EXPECT_EQ(raw.CommandFeedback(raw.Command(off).robot_command_id())
                .full_body_feedback()
                .safe_power_off_feedback()
                .status(),
            api::SafePowerOffCommand::Feedback::STATUS_POWERED_OFF);
  EXPECT_EQ(raw.State().power_state().motor_power_state(), api::PowerState::MOTOR_POWER_STATE_OFF);
}

TEST_F(SdkFlowsTest, LeasesAsBdDefinesThem) {
  Start({});
  RawSpotClient raw(sim_->address(), "first");
  // The holder's own second AcquireLease is refused, and names the holder.
  const api::AcquireLeaseResponse again = raw.AcquireLease();
  EXPECT_EQ(again.status(), api::AcquireLeaseResponse::STATUS_RESOURCE_ALREADY_CLAIMED);
  EXPECT_EQ(again.lease_owner().client_name(), "first");
  const api::ListLeasesResponse listed = raw.ListLeases();
  EXPECT_EQ(listed.resource_tree().resource(), "body");
  ASSERT_EQ(listed.resource_tree().sub_resources_size(), 2);
  std::map<std::string, std::string> owners;
  for (const api::LeaseResource& r : listed.resources())
    owners[r.resource()] = r.lease_owner().client_name();
  for (const char* resource : {"body", "mobility", "full-arm", "arm", "gripper"})
    EXPECT_EQ(owners[resource], "first") << resource;
  // Sub-leases, as the SDK attaches one to each command ([n, 0], then [n, 1]); an older one after
  // them is refused.
  ASSERT_EQ(raw.BecomeEstopEndpoint(absl::Seconds(5)), api::EstopCheckInResponse::STATUS_OK);
  raw.StartEstopKeepAlive(absl::Seconds(5));
  ASSERT_EQ(raw.PowerOn().first, api::STATUS_SUCCESS);
  api::RobotCommand stand;
  stand.mutable_synchronized_command()->mutable_mobility_command()->mutable_stand_request();
  api::Lease first_sub = raw.lease(), second_sub = raw.lease();
  first_sub.add_sequence(0);
  second_sub.add_sequence(1);
  EXPECT_EQ(raw.Command(stand, &first_sub).status(), api::RobotCommandResponse::STATUS_OK);
  EXPECT_EQ(raw.Command(stand, &second_sub).status(), api::RobotCommandResponse::STATUS_OK);
  EXPECT_EQ(raw.Command(stand, &first_sub).lease_use_result().status(),
            api::LeaseUseResult::STATUS_OLDER);
  // Another client takes the arm only: the first keeps the legs (a mobility sub-lease works) but
  // its body lease no longer owns the robot.
  RawSpotClient tablet(sim_->address(), "tablet", /*acquire_lease=*/false);
  auto leases = api::LeaseService::NewStub(tablet.Channel("api.spot.robot"));
  api::TakeLeaseRequest take;
  take.set_resource("full-arm");
  api::TakeLeaseResponse taken;
  {
    auto context = tablet.Context();
    ASSERT_TRUE(leases->TakeLease(context.get(), tablet.WithHeader(take), &taken).ok());
  }
  ASSERT_EQ(taken.status(), api::TakeLeaseResponse::STATUS_OK);
  api::Lease legs = second_sub;
  legs.set_resource("mobility");
  EXPECT_EQ(raw.Command(stand, &legs).status(), api::RobotCommandResponse::STATUS_OK);
  EXPECT_EQ(raw.Command(stand, &second_sub).lease_use_result().status(),
            api::LeaseUseResult::STATUS_OLDER);
}

}  // namespace
}  // namespace losae::spot
