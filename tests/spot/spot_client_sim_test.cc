// The real spot_client against the real losae-spot-sim over gRPC, through the whole sequence of
// SPOT_API.md §17, and the failures a robot can answer with.
#include <cmath>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "bosdyn/api/auth.grpc.pb.h"
#include "bosdyn/api/directory.grpc.pb.h"
#include "bosdyn/api/graph_nav/graph_nav.grpc.pb.h"
#include "bosdyn/api/image.grpc.pb.h"
#include "bosdyn/api/lease.grpc.pb.h"
#include "bosdyn/api/manipulation_api.grpc.pb.h"
#include "bosdyn/api/robot_command.grpc.pb.h"
#include "bosdyn/api/time_sync.grpc.pb.h"
#include "common/spot_client/robot.h"
#include "common/world/world.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/time_util.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "losae/v1/sim_control.grpc.pb.h"
#include "opencv2/aruco.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "tests/spot/raw_spot_client.h"
#include "tests/testing/subprocess.h"

namespace losae::spot {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

const std::string kWorld = std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json";

class SpotClientSimTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string password_file = absl::StrCat(::testing::TempDir(), "/sim_password");
    std::ofstream(password_file) << "s3cret-robot-pass\n";
    absl::StatusOr<testing::RunningService> sim = testing::StartService(
        LOSAE_SPOT_SIM, {"--world=" + kWorld, "--start=hs4", "--username=operator",
                         "--password_file=" + password_file, "--sim_control"});
    ASSERT_TRUE(sim.ok()) << sim.status();
    sim_.emplace(*std::move(sim));
    control_ = v1::SimControl::NewStub(
        grpc::CreateChannel(sim_->address(), grpc::InsecureChannelCredentials()));
  }

  RobotConfig Config(const std::string& password = "s3cret-robot-pass") {
    RobotConfig config;
    config.address = sim_->address();
    config.username = "operator";
    config.password = password;
    config.client_name = "spot-client-test";
    config.poll_period = absl::Milliseconds(10);
    return config;
  }

  v1::GetGroundTruthResponse Truth() {
    grpc::ClientContext context;
    v1::GetGroundTruthResponse truth;
    EXPECT_TRUE(control_->GetGroundTruth(&context, {}, &truth).ok());
    return truth;
  }

  void SetFaults(const v1::SetFaultsRequest& faults) {
    grpc::ClientContext context;
    v1::SetFaultsResponse response;
    ASSERT_TRUE(control_->SetFaults(&context, faults, &response).ok());
  }

  std::optional<testing::RunningService> sim_;
  std::unique_ptr<v1::SimControl::Stub> control_;
};

// The hand pose (in the body frame) that looks from `hand` at `target` (both in the body frame).
geometry::Se3 LookFrom(geometry::Vec3 hand, geometry::Vec3 target) {
  geometry::Vec3 x = {target.x - hand.x, target.y - hand.y, target.z - hand.z};
  const double n = std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z);
  x = {x.x / n, x.y / n, x.z / n};
  geometry::Vec3 y = {-x.y, x.x, 0};  // up × x
  const double m = std::hypot(y.x, y.y);
  y = {y.x / m, y.y / m, 0};
  const geometry::Vec3 z = {x.y * y.z - x.z * y.y, x.z * y.x - x.x * y.z, x.x * y.y - x.y * y.x};
  return geometry::Se3::FromMatrix(hand, {x.x, y.x, z.x, x.y, y.y, z.y, x.z, y.z, z.z});
}

TEST_F(SpotClientSimTest, TheWholeSequenceFromLoginToPowerOff) {
  std::unique_ptr<Robot> robot = MakeGrpcRobot(Config());
  ASSERT_TRUE(robot->Connect().ok());  // auth → directory → time sync → lease → localization
  ASSERT_TRUE(robot->PowerOnAndStand().ok());
  std::vector<double> remaining;
  ASSERT_TRUE(
      robot
          ->NavigateTo("ts2",
                       [&](const NavigationProgress& p) { remaining.push_back(p.remaining_m); })
          .ok());
  EXPECT_FALSE(remaining.empty());
  auto world = world::LoadWorldFile(kWorld);
  auto graph = world::BuildGraph(*world);
  const double geodesic =
      graph->From(*graph->IndexOf("hs4")).distance[static_cast<size_t>(*graph->IndexOf("ts2"))];
  v1::GetGroundTruthResponse truth = Truth();
  EXPECT_EQ(truth.robot_waypoint_id(), "ts2");
  EXPECT_NEAR(truth.odometer(), geodesic, 1e-9);
  absl::StatusOr<RobotMap> map = robot->DownloadMap();
  ASSERT_TRUE(map.ok()) << map.status();
  ASSERT_EQ(map->waypoints.size(), world->waypoints.size());
  ASSERT_EQ(map->edges.size(), world->edges.size());
  EXPECT_NEAR(map->waypoints[3].x, world->waypoints[3].x, 1e-9);
  for (size_t i = 0; i < map->edges.size(); ++i) {  // lengths, overrides included, come through
    const auto& e = world->edges[i];
    const int a = *graph->IndexOf(e.from), b = *graph->IndexOf(e.to);
    const double expected =
        e.length.value_or(std::hypot(graph->x(a) - graph->x(b), graph->y(a) - graph->y(b)));
    EXPECT_NEAR(map->edges[i].length, expected, 1e-9) << e.from << "-" << e.to;
  }
  absl::StatusOr<RobotStatus> status = robot->Status();
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_TRUE(status->motors_on);
  EXPECT_EQ(status->waypoint_id, "ts2");
  EXPECT_TRUE(status->lease_problem.empty());

  // Point the hand camera at the hammer at ts2 and capture.
  const world::Object* hammer = nullptr;
  for (const world::Object& o : world->objects) {
    if (o.label == "hammer") hammer = &o;
  }
  ASSERT_NE(hammer, nullptr);
  // Odometry is not the map (it starts at a random pose and drifts): GraphNav's localization of the
  // same instant relates the two.
  ASSERT_TRUE(status->localized);
  const geometry::Se3 map_T_body =
      geometry::Se3::FromYaw(status->map_pose.x, status->map_pose.y, 0, status->map_pose.yaw);
  const geometry::Se3 odom_T_body =
      geometry::Se3::FromYaw(status->odom_pose.x, status->odom_pose.y, 0, status->odom_pose.yaw);
  EXPECT_GT(std::hypot(map_T_body.t.x - odom_T_body.t.x, map_T_body.t.y - odom_T_body.t.y), 0.1);
  const geometry::Se3 odom_T_map = MapFromOdom(*status).Inverse();
  const geometry::Vec3 hammer_in_map = {hammer->x, hammer->y, hammer->z + 0.15};
  const geometry::Vec3 target = map_T_body.Inverse().Apply(hammer_in_map);
  ASSERT_TRUE(robot->SetHandPose(LookFrom({0.2, 0.0, 1.3}, target)).ok());
  absl::StatusOr<CameraImage> image = robot->Capture();
  ASSERT_TRUE(image.ok()) << image.status();
  ASSERT_EQ(image->width, 640);
  ASSERT_EQ(image->rgb.size(), 640u * 480u * 3u);
  ASSERT_EQ(image->depth_mm.size(), 640u * 480u);
  cv::Mat rgb(image->height, image->width, CV_8UC3, image->rgb.data());
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_250),
                           corners, ids);
  EXPECT_THAT(ids, Contains(*hammer->marker_id));

  // The hammer's pixel from the camera pose the robot reported, then grasp it.
  const geometry::Vec3 in_camera =
      image->odom_T_camera.Inverse().Apply(odom_T_map.Apply(hammer_in_map));
  ASSERT_GT(in_camera.z, 0);
  const double u = image->fx * in_camera.x / in_camera.z + image->cx;
  const double v = image->fy * in_camera.y / in_camera.z + image->cy;
  EXPECT_GE(u, 0);
  EXPECT_LT(u, 640);
  ASSERT_TRUE(robot->GraspAtPixel(u, v).ok());
  v1::GetGroundTruthResponse holding = Truth();
  EXPECT_EQ(holding.held_object(), "hammer");
  ASSERT_GT(holding.objects_size(), 0);
  EXPECT_EQ(holding.objects(holding.objects_size() - 1).label(), "hammer");  // now with the robot
  EXPECT_NEAR(holding.objects(holding.objects_size() - 1).position().z(), 0.5, 1e-9);
  // Holding it: the arm state says so, a stow is refused (it would drop it), carrying works.
  absl::StatusOr<RobotStatus> holding_status = robot->Status();
  ASSERT_TRUE(holding_status.ok());
  EXPECT_TRUE(holding_status->holding_item);
  EXPECT_FALSE(holding_status->arm_stowed);
  const absl::Status stow = robot->Stow();
  EXPECT_EQ(RobotErrorOf(stow), RobotError::kRejected) << stow;
  EXPECT_THAT(std::string(stow.message()), HasSubstr("STALLED_HOLDING_ITEM"));
  ASSERT_TRUE(robot->Carry().ok());
  // Put down: the claw opens, the hammer falls to the ground below the hand, and the arm stows.
  ASSERT_TRUE(robot->Release().ok());
  v1::GetGroundTruthResponse released = Truth();
  EXPECT_EQ(released.held_object(), "");
  ASSERT_EQ(released.objects(released.objects_size() - 1).label(), "hammer");
  EXPECT_EQ(released.objects(released.objects_size() - 1).position().z(), 0);
  EXPECT_EQ(released.objects(released.objects_size() - 1).marker_id(), *hammer->marker_id);
  EXPECT_TRUE(robot->Stow().ok());
  ASSERT_TRUE(robot->PowerOff().ok());
  EXPECT_TRUE(robot->Disconnect().ok());  // returns the lease
  // The lease is free again: another client can take the robot.
  std::unique_ptr<Robot> next = MakeGrpcRobot(Config());
  EXPECT_TRUE(next->Connect().ok());
  EXPECT_TRUE(next->Disconnect().ok());
}

TEST_F(SpotClientSimTest, AWrongPasswordIsAClearAuthenticationError) {
  std::unique_ptr<Robot> robot = MakeGrpcRobot(Config("wrong"));
  absl::Status status = robot->Connect();
  EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_THAT(std::string(status.message()), HasSubstr("STATUS_INVALID_LOGIN"));
  EXPECT_THAT(std::string(status.message()), ::testing::Not(HasSubstr("wrong")));
  EXPECT_THAT(sim_->process.Output(), ::testing::Not(HasSubstr("s3cret-robot-pass")));
}

// ListServiceEntries without a token, on a channel to `authority`.
grpc::Status ListServicesAt(const std::string& address, const std::string& authority) {
  grpc::ChannelArguments args;
  args.SetString(GRPC_ARG_DEFAULT_AUTHORITY, authority);
  auto stub = bosdyn::api::DirectoryService::NewStub(
      grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
  grpc::ClientContext context;
  bosdyn::api::ListServiceEntriesResponse response;
  return stub->ListServiceEntries(&context, {}, &response);
}

TEST_F(SpotClientSimTest, CallsWithoutATokenAreUnauthenticated) {
  EXPECT_EQ(ListServicesAt(sim_->address(), "api.spot.robot").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(SpotClientSimTest, ACallToTheWrongAuthorityIsNotRouted) {
  const grpc::Status status = ListServicesAt(sim_->address(), "graph-nav.spot.robot");
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNIMPLEMENTED);
  EXPECT_THAT(status.error_message(), HasSubstr("api.spot.robot"));
}

TEST_F(SpotClientSimTest, ACommandWithoutTheLeaseIsRejected) {
  std::unique_ptr<Robot> robot = MakeGrpcRobot(Config());
  ASSERT_TRUE(robot->Connect().ok());
  // Another client takes the lease over: this one's commands are refused, and it says so.
  v1::SetFaultsRequest revoke;
  revoke.set_revoke_lease(true);
  SetFaults(revoke);
  absl::Status status = robot->PowerOnAndStand();
  EXPECT_EQ(status.code(), absl::StatusCode::kAborted);
  EXPECT_THAT(std::string(status.message()), HasSubstr("lease"));
  absl::StatusOr<RobotStatus> robot_status = robot->Status();
  ASSERT_TRUE(robot_status.ok());
  EXPECT_FALSE(robot_status->lease_problem.empty());
}

TEST_F(SpotClientSimTest, InjectedFaultsSurfaceAsStatusesOfTheirKind) {
  std::unique_ptr<Robot> robot = MakeGrpcRobot(Config());
  ASSERT_TRUE(robot->Connect().ok());
  ASSERT_TRUE(robot->PowerOnAndStand().ok());
  v1::SetFaultsRequest faults;
  faults.set_navigation_failure_rate(1.0);
  faults.set_image_error_rate(1.0);
  SetFaults(faults);
  const absl::Status navigation = robot->NavigateTo("ts2", nullptr);
  EXPECT_EQ(navigation.code(), absl::StatusCode::kAborted);
  EXPECT_THAT(std::string(navigation.message()), HasSubstr("STATUS_STUCK"));
  EXPECT_EQ(RobotErrorOf(navigation), RobotError::kStuck);
  const absl::Status capture = robot->Capture().status();
  EXPECT_EQ(capture.code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(RobotErrorOf(capture), RobotError::kUnavailable);
  const absl::Status nowhere = robot->NavigateTo("no-such-waypoint", nullptr);
  EXPECT_EQ(nowhere.code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(RobotErrorOf(nowhere), RobotError::kNoRoute);
  // The robot answers an estop with ROBOT_IMPAIRED or NOT_POWERED_ON; the client asks the estop
  // service why, and says "estopped".
  v1::SetFaultsRequest estop;
  estop.set_estop(true);
  SetFaults(estop);
  const absl::Status estopped = robot->NavigateTo("ts2", nullptr);
  EXPECT_EQ(RobotErrorOf(estopped), RobotError::kEstopped) << estopped;
  EXPECT_THAT(std::string(estopped.message()), HasSubstr("ESTOP_LEVEL_CUT"));
  EXPECT_EQ(RobotErrorOf(robot->WalkTo({0, 0, 0})), RobotError::kEstopped);
  const absl::Status power = robot->PowerOnAndStand();
  EXPECT_EQ(power.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(RobotErrorOf(power), RobotError::kEstopped);
  absl::StatusOr<RobotStatus> status = robot->Status();
  ASSERT_TRUE(status.ok());
  EXPECT_TRUE(status->estopped);
  EXPECT_TRUE(robot->Disconnect().ok());
}

TEST_F(SpotClientSimTest, ALostLeaseIsTakenAgainAndConnectingTwiceIsSafe) {
  std::unique_ptr<Robot> robot = MakeGrpcRobot(Config());
  ASSERT_TRUE(robot->Connect().ok());
  ASSERT_TRUE(robot->PowerOnAndStand().ok());
  v1::SetFaultsRequest revoke;
  revoke.set_revoke_lease(true);
  SetFaults(revoke);
  EXPECT_EQ(RobotErrorOf(robot->NavigateTo("ts2", nullptr)), RobotError::kLeaseLost);
  ASSERT_TRUE(robot->Reacquire().ok());
  absl::StatusOr<RobotStatus> status = robot->Status();
  ASSERT_TRUE(status.ok());
  EXPECT_TRUE(status->lease_problem.empty()) << status->lease_problem;
  EXPECT_TRUE(robot->NavigateTo("ts2", nullptr).ok());
  // A second Connect starts the session over (it used to abort the process: the keep-alive thread
  // was assigned while still running).
  SetFaults(revoke);
  ASSERT_TRUE(robot->Connect().ok());
  EXPECT_TRUE(robot->NavigateTo("hs4", nullptr).ok());
  EXPECT_TRUE(robot->Disconnect().ok());
}

TEST_F(SpotClientSimTest, ALeaseAnotherClientHoldsIsNotTaken) {
  std::unique_ptr<Robot> robot = MakeGrpcRobot(Config());
  ASSERT_TRUE(robot->Connect().ok());
  v1::SetFaultsRequest revoke;
  revoke.set_revoke_lease(true);
  SetFaults(revoke);
  RobotConfig other_config = Config();
  other_config.client_name = "tablet-teleop";
  std::unique_ptr<Robot> other = MakeGrpcRobot(other_config);
  ASSERT_TRUE(other->Connect().ok());
  const absl::Status again = robot->Reacquire();
  EXPECT_EQ(RobotErrorOf(again), RobotError::kLeaseLost);
  EXPECT_THAT(std::string(again.message()), HasSubstr("STATUS_RESOURCE_ALREADY_CLAIMED"));
  EXPECT_THAT(std::string(again.message()), HasSubstr("tablet-teleop"));
  EXPECT_TRUE(other->Disconnect().ok());
}

TEST_F(SpotClientSimTest, ImagesComeInTheFormatAskedFor) {
  RawSpotClient raw(sim_->address());
  auto images = bosdyn::api::ImageService::NewStub(raw.Channel("api.spot.robot"));
  namespace api = bosdyn::api;
  api::GetImageRequest request;
  request.add_image_requests()->set_image_source_name("hand_color_image");  // no format: JPEG
  api::ImageRequest* grey = request.add_image_requests();
  grey->set_image_source_name("hand_color_image");
  grey->set_image_format(api::Image::FORMAT_RAW);
  grey->set_pixel_format(api::Image::PIXEL_FORMAT_GREYSCALE_U8);
  api::ImageRequest* rle = request.add_image_requests();
  rle->set_image_source_name("hand_color_image");
  rle->set_image_format(api::Image::FORMAT_RLE);
  api::GetImageResponse response;
  auto context = raw.Context();
  const grpc::Status status = images->GetImage(context.get(), request, &response);
  ASSERT_TRUE(status.ok()) << status.error_code() << ": " << status.error_message();
  ASSERT_EQ(response.image_responses_size(), 3);
  const api::Image& jpeg = response.image_responses(0).shot().image();
  EXPECT_EQ(jpeg.format(), api::Image::FORMAT_JPEG);
  const cv::Mat decoded =
      cv::imdecode(std::vector<uint8_t>(jpeg.data().begin(), jpeg.data().end()), cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.cols, 640);
  const api::Image& grey_image = response.image_responses(1).shot().image();
  EXPECT_EQ(grey_image.pixel_format(), api::Image::PIXEL_FORMAT_GREYSCALE_U8);
  EXPECT_EQ(grey_image.data().size(), 640u * 480u);
  EXPECT_EQ(response.image_responses(2).status(),
            api::ImageResponse::STATUS_UNSUPPORTED_IMAGE_FORMAT_REQUESTED);
}

TEST_F(SpotClientSimTest, APickIsAimedWithTheRequestsOwnCameraAndSnapshot) {
  RawSpotClient raw(sim_->address());
  auto manipulation =
      bosdyn::api::ManipulationApiService::NewStub(raw.Channel("manipulation.spot.robot"));
  bosdyn::api::ManipulationApiRequest request;
  *request.mutable_lease() = raw.lease();
  request.mutable_pick_object_in_image()->mutable_pixel_xy()->set_x(320);
  request.mutable_pick_object_in_image()->mutable_pixel_xy()->set_y(240);
  bosdyn::api::ManipulationApiResponse response;
  auto context = raw.Context();
  const grpc::Status status = manipulation->ManipulationApi(context.get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("transforms_snapshot_for_camera"));
}

TEST_F(SpotClientSimTest, NavigateToChecksTheClockAndTheEndTimeAsTheRobotDoes) {
  RawSpotClient raw(sim_->address());
  raw.ReadyToWalk();
  namespace gn = bosdyn::api::graph_nav;
  EXPECT_EQ(raw.NavigateTo("ts2", "", absl::Seconds(2)).status(),
            gn::NavigateToResponse::STATUS_NO_TIMESYNC);
  EXPECT_EQ(raw.NavigateTo("ts2", "a-clock-never-synced", absl::Seconds(2)).status(),
            gn::NavigateToResponse::STATUS_NO_TIMESYNC);
  const std::string clock = raw.SyncClock();
  EXPECT_EQ(raw.NavigateTo("ts2", clock, -absl::Seconds(1)).status(),
            gn::NavigateToResponse::STATUS_EXPIRED);
  EXPECT_EQ(raw.NavigateTo("ts2", clock, absl::Seconds(2)).status(),
            gn::NavigateToResponse::STATUS_OK);
}

// A simulator of its own, with `flags` beside the usual ones, and a client config for it.
testing::RunningService StartSim(const std::vector<std::string>& flags) {
  const std::string password_file = absl::StrCat(::testing::TempDir(), "/sim_password_own");
  std::ofstream(password_file) << "s3cret-robot-pass\n";
  std::vector<std::string> args = {"--world=" + kWorld, "--start=hs4", "--username=operator",
                                   "--password_file=" + password_file, "--sim_control"};
  args.insert(args.end(), flags.begin(), flags.end());
  absl::StatusOr<testing::RunningService> sim = testing::StartService(LOSAE_SPOT_SIM, args);
  EXPECT_TRUE(sim.ok()) << sim.status();
  return *std::move(sim);
}

RobotConfig ConfigFor(const testing::RunningService& sim) {
  RobotConfig config;
  config.address = sim.address();
  config.username = "operator";
  config.password = "s3cret-robot-pass";
  config.poll_period = absl::Milliseconds(10);
  return config;
}

TEST(SpotClientSimOwnTest, WithoutAFiducialInViewTheRobotIsNotLocalized) {
  testing::RunningService sim = StartSim({"--fiducial_range_m=0.5"});
  std::unique_ptr<Robot> robot = MakeGrpcRobot(ConfigFor(sim));
  ASSERT_TRUE(robot->Connect().ok());  // at its dock
  ASSERT_TRUE(robot->PowerOnAndStand().ok());
  ASSERT_TRUE(robot->NavigateTo("ts2", nullptr).ok());
  auto control = v1::SimControl::NewStub(
      grpc::CreateChannel(sim.address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  v1::RebootResponse rebooted;
  ASSERT_TRUE(control->Reboot(&context, {}, &rebooted).ok());
  // Rebooted at ts2, where no marker is within 0.5 m: GraphNav cannot localize, and says why.
  const absl::Status connected = robot->Connect();
  EXPECT_EQ(RobotErrorOf(connected), RobotError::kNotLocalized) << connected;
  EXPECT_THAT(std::string(connected.message()), HasSubstr("no fiducial in view"));
  absl::StatusOr<RobotStatus> status = robot->Status();
  ASSERT_TRUE(status.ok());
  EXPECT_FALSE(status->localized);
  ASSERT_TRUE(robot->PowerOnAndStand().ok());
  EXPECT_EQ(RobotErrorOf(robot->NavigateTo("hs4", nullptr)), RobotError::kNotLocalized);
}

TEST(SpotClientSimOwnTest, ANavigationNotRenewedStopsAtItsEndTime) {
  const testing::RunningService sim = StartSim({"--time_scale=1"});
  RawSpotClient raw(sim.address());
  raw.ReadyToWalk();
  namespace gn = bosdyn::api::graph_nav;
  const std::string clock = raw.SyncClock();
  // Margins of 0.5 s or more, for a loaded machine; the walk itself takes many seconds.
  const gn::NavigateToResponse started = raw.NavigateTo("ts2", clock, absl::Milliseconds(1500));
  ASSERT_EQ(started.status(), gn::NavigateToResponse::STATUS_OK);
  EXPECT_EQ(raw.Feedback(started.command_id()).status(),
            gn::NavigationFeedbackResponse::STATUS_FOLLOWING_ROUTE);
  // Renewed once, then the client goes quiet: the robot stops at the renewed end time.
  absl::SleepFor(absl::Milliseconds(300));
  ASSERT_EQ(raw.NavigateTo("ts2", clock, absl::Milliseconds(1500), started.command_id()).status(),
            gn::NavigateToResponse::STATUS_OK);
  absl::SleepFor(absl::Milliseconds(1000));
  EXPECT_EQ(raw.Feedback(started.command_id()).status(),
            gn::NavigationFeedbackResponse::STATUS_FOLLOWING_ROUTE);
  absl::SleepFor(absl::Milliseconds(1000));
  EXPECT_EQ(raw.Feedback(started.command_id()).status(),
            gn::NavigationFeedbackResponse::STATUS_COMMAND_TIMED_OUT);
}

TEST(SpotClientSimOwnTest, UnderAnExternalEstopPowerWaitsForTheOperatorsEndpoint) {
  const testing::RunningService sim = StartSim({});
  RobotConfig config = ConfigFor(sim);
  config.estop_mode = RobotConfig::EstopMode::kExternal;
  std::unique_ptr<Robot> robot = MakeGrpcRobot(config);
  ASSERT_TRUE(robot->Connect().ok());
  // Nobody holds the estop: power-on is refused, saying why.
  const absl::Status refused = robot->PowerOnAndStand();
  EXPECT_EQ(RobotErrorOf(refused), RobotError::kEstopped) << refused;
  EXPECT_THAT(std::string(refused.message()), HasSubstr("no estop endpoint is configured"));
  absl::StatusOr<RobotStatus> status = robot->Status();
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(status->estop.mode, "external");
  EXPECT_FALSE(status->estop.own_endpoint);
  EXPECT_EQ(status->estop.level, "CUT");
  // The operator's endpoint (a bare client as BD's estop_nogui) allows: power comes on.
  RawSpotClient operator_estop(sim.address(), "estop_nogui", /*acquire_lease=*/false);
  ASSERT_EQ(operator_estop.BecomeEstopEndpoint(absl::Seconds(3)),
            bosdyn::api::EstopCheckInResponse::STATUS_OK);
  operator_estop.StartEstopKeepAlive(absl::Seconds(3));
  EXPECT_TRUE(robot->PowerOnAndStand().ok());
  status = robot->Status();
  ASSERT_TRUE(status.ok());
  EXPECT_TRUE(status->motors_on);
  EXPECT_EQ(status->estop.level, "NONE");
  // The operator presses stop: the motors are cut and the next command says "estopped".
  operator_estop.StopEstopKeepAlive();
  EXPECT_EQ(operator_estop.CheckIn(bosdyn::api::ESTOP_LEVEL_CUT),
            bosdyn::api::EstopCheckInResponse::STATUS_OK);
  EXPECT_EQ(RobotErrorOf(robot->NavigateTo("ts2", nullptr)), RobotError::kEstopped);
}

TEST(SpotClientTlsTest, TheSameClientWorksOverTlsWithTheGeneratedCertificates) {
  const std::string dir = absl::StrCat(::testing::TempDir(), "/sim-certs");
  testing::CommandResult made = testing::RunCommand(
      {"/bin/bash", std::string(LOSAE_SOURCE_DIR) + "/tools/make-sim-certs.sh", dir});
  ASSERT_EQ(made.exit_code, 0) << made.output;
  absl::StatusOr<testing::RunningService> sim = testing::StartService(
      LOSAE_SPOT_SIM, {"--world=" + kWorld, "--start=hs4", "--username=operator", "--password=pw",
                       "--tls_cert=" + dir + "/server.pem", "--tls_key=" + dir + "/server.key"});
  ASSERT_TRUE(sim.ok()) << sim.status();
  EXPECT_THAT(sim->process.Output(), HasSubstr("\"tls\":true"));
  RobotConfig config;
  config.address = sim->address();
  config.username = "operator";
  config.password = "pw";
  config.tls = true;
  config.root_ca_path = dir + "/ca.pem";
  config.poll_period = absl::Milliseconds(10);
  std::unique_ptr<Robot> robot = MakeGrpcRobot(config);
  ASSERT_TRUE(robot->Connect().ok());
  ASSERT_TRUE(robot->PowerOnAndStand().ok());
  EXPECT_TRUE(robot->NavigateTo("hs2", nullptr).ok());
  EXPECT_TRUE(robot->Disconnect().ok());
  // Plaintext to a TLS server does not get through.
  RobotConfig plain = config;
  plain.tls = false;
  plain.rpc_timeout = absl::Seconds(2);
  EXPECT_FALSE(MakeGrpcRobot(plain)->Connect().ok());
}

}  // namespace
}  // namespace losae::spot
