#include "services/spot_sim/core/sim_robot.h"

#include <cmath>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/aruco.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::sim {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

// One estop endpoint registered and checked in at "none", as a client does before power-on
// (SPOT_API.md §8); its challenge is returned for the next check-in.
uint64_t AllowMotorPower(SimRobot* robot, absl::Duration timeout = absl::Hours(1)) {
  EstopConfigSpec active;
  EXPECT_EQ(robot->SetEstopConfig(robot->estop().config().unique_id,
                                  {{"PDB_rooted", "test", "", timeout, {}}}, &active),
            EstopSetResult::kOk);
  EstopEndpointSpec registered;
  EXPECT_EQ(robot->estop().Register(active.unique_id, {"PDB_rooted", "", "", {}, {}},
                                    active.endpoints.at(0), absl::Now(), &registered),
            EstopRegisterResult::kOk);
  uint64_t challenge = 0;
  EXPECT_EQ(robot->estop().CheckIn(registered.unique_id, 0, 0, EstopLevel::kCut, absl::Now(),
                                   &challenge),
            EstopCheckInResult::kIncorrectChallengeResponse);
  EXPECT_EQ(robot->estop().CheckIn(registered.unique_id, challenge, ~challenge, EstopLevel::kNone,
                                   absl::Now(), &challenge),
            EstopCheckInResult::kOk);
  return challenge;
}

// Booted at its dock (the first waypoint) and localized there, as a search starts.
std::unique_ptr<SimRobot> Campus(SimConfig config = {}) {
  auto world =
      world::LoadWorldFile(std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json");
  EXPECT_TRUE(world.ok()) << world.status();
  auto robot = SimRobot::Create(*world, config);
  EXPECT_TRUE(robot.ok()) << robot.status();
  EXPECT_TRUE((*robot)->LocalizeAtFiducial().ok());
  AllowMotorPower(robot->get());
  return *std::move(robot);
}

double Geodesic(const SimRobot& robot, const std::string& from, const std::string& to) {
  auto graph = world::BuildGraph(robot.world());
  return graph->From(*graph->IndexOf(from)).distance[static_cast<size_t>(*graph->IndexOf(to))];
}

TEST(SimRobotTest, OdometryStartsAnywhereAndDriftsAsTheRobotWalks) {
  SimConfig config;
  config.odometry_drift = 0.02;
  config.odometry_yaw_drift_deg_per_m = 0.5;
  std::unique_ptr<SimRobot> robot = Campus(config);
  ASSERT_TRUE(robot->PowerOn().ok());
  ASSERT_TRUE(robot->Stand().ok());
  const BodyPose map0 = robot->body(), odom0 = robot->odom_body();
  // A random origin: odometry's coordinates are not the map's.
  EXPECT_GT(std::hypot(map0.x - odom0.x, map0.y - odom0.y), 0.5);
  ASSERT_TRUE(robot->NavigateTo("ts2").ok());
  const BodyPose map1 = robot->body(), odom1 = robot->odom_body();
  // Odometry overestimates the distance by the drift, and its heading error grows with it: the
  // transform between the two frames is no longer what it was at boot.
  const double walked = std::hypot(map1.x - map0.x, map1.y - map0.y);
  const double seen = std::hypot(odom1.x - odom0.x, odom1.y - odom0.y);
  EXPECT_GT(seen, walked * 1.001);
  const BodyPose boot_odom_of_map1 = robot->OdomFromMap(map1);
  EXPECT_NEAR(boot_odom_of_map1.x, odom1.x, 1e-9);
  const double frame_yaw_then = std::remainder(odom0.yaw - map0.yaw, 2 * M_PI);
  const double frame_yaw_now = std::remainder(odom1.yaw - map1.yaw, 2 * M_PI);
  EXPECT_GT(std::abs(frame_yaw_now - frame_yaw_then), 1e-3);
  // Vision drifts too, less, from an origin of its own.
  const BodyPose vision1 = robot->vision_body();
  EXPECT_GT(std::hypot(vision1.x - odom1.x, vision1.y - odom1.y), 0.5);
  const BodyPose vision_goal = robot->MapFromFrame(true, vision1);
  EXPECT_NEAR(vision_goal.x, map1.x, 1e-9);
  // Odometry's goal is where the robot walks: the round trip through the frames is exact.
  const BodyPose back = robot->MapFromOdom(robot->OdomFromMap({3, 4, 0.5}));
  EXPECT_NEAR(back.x, 3, 1e-9);
  EXPECT_NEAR(back.y, 4, 1e-9);
}

TEST(SimRobotTest, GraphNavNeedsLocalizingFirstAndAfterAReboot) {
  auto world =
      world::LoadWorldFile(std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json");
  auto robot = *SimRobot::Create(*world, SimConfig{}, "ts2");
  AllowMotorPower(robot.get());
  ASSERT_TRUE(robot->PowerOn().ok());
  ASSERT_TRUE(robot->Stand().ok());
  EXPECT_FALSE(robot->localized());
  EXPECT_THAT(std::string(robot->NavigateTo("hs4").status().message()), HasSubstr("not localized"));
  // The dock at ts2, where it booted, is a fiducial in view.
  ASSERT_TRUE(robot->LocalizeAtFiducial().ok());
  ASSERT_TRUE(robot->NavigateTo("hs4").ok());
  const BodyPose odom_before = robot->odom_body();
  robot->Reboot();
  EXPECT_FALSE(robot->localized());
  EXPECT_FALSE(robot->Truth().motors_on);
  const BodyPose odom_after = robot->odom_body();
  EXPECT_GT(std::hypot(odom_after.x - odom_before.x, odom_after.y - odom_before.y), 0.5);
  // A guess far from the truth is refused; the waypoint it stands at is accepted.
  EXPECT_FALSE(robot->LocalizeNear("ts2", 1.0).ok());
  EXPECT_TRUE(robot->LocalizeNear("hs4", 1.0).ok());
}

TEST(SimRobotTest, AFiducialOutOfRangeCannotLocalize) {
  SimConfig config;
  config.fiducial_range_m = 0.1;
  auto world =
      world::LoadWorldFile(std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json");
  auto robot = *SimRobot::Create(*world, config, "ts2");
  AllowMotorPower(robot.get());
  ASSERT_TRUE(robot->LocalizeAtFiducial().ok());  // standing on the dock
  ASSERT_TRUE(robot->PowerOn().ok());
  ASSERT_TRUE(robot->Stand().ok());
  ASSERT_TRUE(robot->NavigateTo("hs4").ok());
  robot->Reboot();
  EXPECT_THAT(std::string(robot->LocalizeAtFiducial().message()), HasSubstr("no fiducial in view"));
}

TEST(SimRobotTest, NavigationWalksTheGeodesicAndTheOdometerCountsIt) {
  auto robot = Campus();
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "hs4").ok());
  EXPECT_EQ(robot->NavigateTo("ts2").status().code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(robot->PowerOn().ok());
  ASSERT_TRUE(robot->Stand().ok());
  absl::StatusOr<uint32_t> id = robot->NavigateTo("ts2");
  ASSERT_TRUE(id.ok());
  MotionFeedback feedback = robot->NavigationFeedback(*id);
  EXPECT_EQ(feedback.status, MotionStatus::kReached);  // time scale 0: instant
  GroundTruth truth = robot->Truth();
  EXPECT_EQ(truth.waypoint_id, "ts2");
  EXPECT_NEAR(truth.odometer_m, Geodesic(*robot, "hs4", "ts2"), 1e-9);
  // ws3-wa3 has an overridden length: the odometer counts the edge, not the straight line.
  ASSERT_TRUE(robot->NavigateTo("ws3").ok());
  const double before = robot->Truth().odometer_m;
  ASSERT_TRUE(robot->NavigateTo("wa3").ok());
  EXPECT_NEAR(robot->Truth().odometer_m - before, Geodesic(*robot, "ws3", "wa3"), 1e-9);
  EXPECT_EQ(robot->NavigateTo("nowhere").status().code(), absl::StatusCode::kNotFound);
}

// The simulated clock: the walk at the walking speed, turns in place at the turning rate and
// look_seconds per hand image, at any time scale (here instant); a Reset starts it again.
TEST(SimRobotTest, TheClockCountsWalksTurnsAndLooks) {
  auto robot = Campus();
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "hs4").ok());
  EXPECT_EQ(robot->Truth().clock_seconds, 0.0);
  ASSERT_TRUE(robot->PowerOn().ok());
  ASSERT_TRUE(robot->Stand().ok());
  ASSERT_TRUE(robot->NavigateTo("ts2").ok());
  ASSERT_TRUE(robot->CaptureHand().ok());
  ASSERT_TRUE(robot->CaptureHand().ok());
  const double walked_and_looked =
      Geodesic(*robot, "hs4", "ts2") / SimConfig().walk_speed_mps + 2 * SimConfig().look_seconds;
  EXPECT_NEAR(robot->Truth().clock_seconds, walked_and_looked, 1e-9);
  // A quarter turn in place, then back by the short way round (from just under a half turn).
  const BodyPose at = robot->body();
  ASSERT_TRUE(robot->WalkTo({at.x, at.y, at.yaw + M_PI / 2}).ok());
  ASSERT_TRUE(robot->WalkTo({at.x, at.y, at.yaw + M_PI / 2 - 1.9 * M_PI}).ok());
  EXPECT_NEAR(robot->Truth().clock_seconds,
              walked_and_looked + (M_PI / 2 + 0.1 * M_PI) / SimConfig().turn_rate_rad_s, 1e-9);
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "hs4").ok());
  EXPECT_EQ(robot->Truth().clock_seconds, 0.0);
}

TEST(SimRobotTest, RealTimeNavigationIsInProgressUntilItArrives) {
  SimConfig config;
  config.time_scale = 0.01;  // 100x faster than real time
  config.walk_speed_mps = 1.0;
  auto robot = Campus(config);
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "ts1").ok());
  ASSERT_TRUE(robot->PowerOn().ok() && robot->Stand().ok());
  absl::StatusOr<uint32_t> id = robot->NavigateTo("ts3");  // about 8 m: 80 ms at 100x
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(robot->NavigationFeedback(*id).status, MotionStatus::kInProgress);
  EXPECT_GT(robot->NavigationFeedback(*id).remaining_m, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(robot->NavigationFeedback(*id).status, MotionStatus::kReached);
  EXPECT_EQ(robot->current_waypoint(), "ts3");
}

TEST(SimRobotTest, TheTimeScaleCanChangeMidWalkWithoutAJump) {
  auto robot = Campus();  // instant
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "ts1").ok());
  ASSERT_TRUE(robot->PowerOn().ok() && robot->Stand().ok());
  EXPECT_EQ(robot->SetTimeScale(-1).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(robot->SetTimeScale(std::nan("")).code(), absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE(robot->SetTimeScale(1.0).ok());  // real time: 8 m take 8 s
  absl::StatusOr<uint32_t> id = robot->NavigateTo("ts3");
  ASSERT_TRUE(id.ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // 0.3 m on
  const MotionFeedback walking = robot->NavigationFeedback(*id);
  EXPECT_EQ(walking.status, MotionStatus::kInProgress);
  // GraphNav's remaining route: the waypoints ahead, not the one left behind; the goal last.
  ASSERT_FALSE(walking.remaining_route.empty());
  EXPECT_EQ(walking.remaining_route.back(), "ts3");
  EXPECT_THAT(walking.remaining_route, ::testing::Not(::testing::Contains("ts1")));
  // Faster now: the walk goes on from where it was, not from the start or the end.
  ASSERT_TRUE(robot->SetTimeScale(0.01).ok());
  const MotionFeedback faster = robot->NavigationFeedback(*id);
  EXPECT_EQ(faster.status, MotionStatus::kInProgress);
  EXPECT_LE(faster.remaining_m, walking.remaining_m);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(robot->NavigationFeedback(*id).status, MotionStatus::kReached);
  EXPECT_EQ(robot->current_waypoint(), "ts3");
}

TEST(SimRobotTest, WalkingOffTheGraphCountsTheStraightLine) {
  auto robot = Campus();
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "ts2").ok());
  ASSERT_TRUE(robot->PowerOn().ok() && robot->Stand().ok());
  const BodyPose start = robot->body();
  absl::StatusOr<uint32_t> walk = robot->WalkTo({start.x + 0.6, start.y + 0.8, 0.5});
  ASSERT_TRUE(walk.ok());
  EXPECT_EQ(robot->WalkFeedback(*walk).status, MotionStatus::kReached);
  EXPECT_NEAR(robot->Truth().odometer_m, 1.0, 1e-9);
  EXPECT_NEAR(robot->body().yaw, 0.5, 1e-12);
  // Back on the graph through the nearest waypoint.
  ASSERT_TRUE(robot->NavigateTo("ts2").ok());
  EXPECT_NEAR(robot->Truth().odometer_m, 2.0, 1e-9);
}

// The marker ids a capture of the hammer at ts2 (6.4, 28.4, 0.8) shows, the hand at `hand` in the
// body frame.
std::vector<int> IdsSeenOfTheHammer(SimRobot* robot, Point3d hand) {
  EXPECT_TRUE(robot->SetHandPose(hand, 0, 0).ok());
  EXPECT_TRUE(robot->PointCameraAt({6.4, 28.4, 0.95}).ok());
  absl::StatusOr<Capture> capture = robot->CaptureHand();
  EXPECT_TRUE(capture.ok());
  cv::Mat gray;
  cv::cvtColor(capture->view.rgb, gray, cv::COLOR_RGB2GRAY);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_250),
                           corners, ids);
  return ids;
}

// The same, the body first walked to `from_m` west of the hammer.
std::vector<int> IdsSeenAtTheHammer(SimRobot* robot, double from_m = 4.0) {
  EXPECT_TRUE(robot->WalkTo({6.4 - from_m, 28.4, 0}).ok());
  return IdsSeenOfTheHammer(robot, {0.2, 0, 1.3});
}

TEST(SimRobotTest, TheHandCameraSeesTheObjectsAtAWaypointAndTheirMarkersDecode) {
  auto robot = Campus();
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "ts2").ok());
  ASSERT_TRUE(robot->PowerOn().ok());
  // Raise the hand and look at the hammer.
  const std::vector<int> ids = IdsSeenOfTheHammer(robot.get(), {0.2, -0.3, 1.3});
  int hammer_marker = -1;
  for (const world::Object& o : robot->world().objects) {
    if (o.label == "hammer") hammer_marker = *o.marker_id;
  }
  EXPECT_THAT(ids, Contains(hammer_marker));
}

TEST(SimRobotTest, TheCameraCanBeReadWrongAsARealDetectorIs) {
  auto world =
      world::LoadWorldFile(std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json");
  ASSERT_TRUE(world.ok());
  const std::string target = world->trials.at(0).target;
  world->lookalikes = {{"hammer", target}};
  ASSERT_TRUE(world::ValidateWorld(*world).ok());
  const std::map<int, std::string> labels = world::MarkerLabels(*world);
  int hammer = -1, partner = -1;
  for (const auto& [id, label] : labels) {
    if (label == "hammer") hammer = id;
    if (label == target) partner = id;
  }
  SimConfig config;
  config.misreading.lookalike_rate = 1;
  auto robot = *SimRobot::Create(*world, config, "ts2");
  AllowMotorPower(robot.get());
  ASSERT_TRUE(robot->PowerOn().ok() && robot->Stand().ok());
  // The hammer alone on the farm: nothing stands between it and the camera.
  for (const SimObject& o : robot->Truth().objects)
    if (o.label != "hammer") {
      ASSERT_TRUE(robot->RemoveObject(o.label).ok());
    }
  // A look-alike: from 4 m the hammer shows its partner's marker; from close it is told apart.
  std::vector<int> ids = IdsSeenAtTheHammer(robot.get());
  EXPECT_THAT(ids, Contains(partner));
  EXPECT_THAT(ids, ::testing::Not(Contains(hammer)));
  ids = IdsSeenAtTheHammer(robot.get(), 0.8);
  EXPECT_THAT(ids, Contains(hammer));
  EXPECT_THAT(ids, ::testing::Not(Contains(partner)));
  // Per frame: at half the rate, some frames read right and some wrong.
  config.misreading.lookalike_rate = 0.5;
  ASSERT_TRUE(robot->SetMisreading(config.misreading).ok());
  int right = 0, wrong = 0;
  for (int i = 0; i < 30; ++i) {
    ids = IdsSeenAtTheHammer(robot.get());
    right += std::count(ids.begin(), ids.end(), hammer) > 0;
    wrong += std::count(ids.begin(), ids.end(), partner) > 0;
  }
  EXPECT_GT(right, 5);
  EXPECT_GT(wrong, 5);
  // A false detection: every frame, some object in view shows a label it is not — the ids seen
  // differ from those of a frame read right.
  ASSERT_TRUE(robot->SetMisreading({0.0, 0.0, 0.0}).ok());
  std::vector<int> truly = IdsSeenAtTheHammer(robot.get());
  std::sort(truly.begin(), truly.end());
  ASSERT_FALSE(truly.empty());
  ASSERT_TRUE(robot->SetMisreading({1.0, 0.0, 0.0}).ok());
  for (int i = 0; i < 5; ++i) {
    ids = IdsSeenAtTheHammer(robot.get());
    std::sort(ids.begin(), ids.end());
    EXPECT_NE(ids, truly) << i;
  }
  EXPECT_EQ(robot->SetMisreading({1.5, 0, 0}).code(), absl::StatusCode::kInvalidArgument);
  // A look-alike pair must name two labels of the farm.
  world->lookalikes = {{"hammer", "unicorn"}};
  EXPECT_THAT(std::string(world::ValidateWorld(*world).message()), HasSubstr("unicorn"));
}

TEST(SimRobotTest, GraspingAtThePixelOfAnObjectHoldsIt) {
  auto robot = Campus();
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "ts2").ok());
  ASSERT_TRUE(robot->PowerOn().ok());
  ASSERT_TRUE(robot->SetHandPose({0.2, -0.3, 1.3}, 0, 0).ok());
  ASSERT_TRUE(robot->PointCameraAt({6.4, 28.4, 0.95}).ok());
  absl::StatusOr<Capture> capture = robot->CaptureHand();
  ASSERT_TRUE(capture.ok());
  double u = 0, v = 0;
  ASSERT_TRUE(Project(capture->camera, capture->camera_pose, {6.4, 28.4, 0.95}, &u, &v));
  absl::StatusOr<uint32_t> pick = robot->PickAtPixel(*capture, u, v);
  ASSERT_TRUE(pick.ok());
  MotionFeedback grasp = robot->PickFeedback(*pick);
  EXPECT_EQ(grasp.status, MotionStatus::kReached) << grasp.grasp_failure;
  EXPECT_EQ(robot->Truth().held_object, "hammer");
  // A pixel of sky holds nothing.
  absl::StatusOr<uint32_t> miss = robot->PickAtPixel(*capture, 320, 2);
  ASSERT_TRUE(miss.ok());
  EXPECT_EQ(robot->PickFeedback(*miss).status, MotionStatus::kFailed);
  EXPECT_EQ(robot->PickAtPixel(*capture, -1, 5).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(SimRobotTest, AuthAndLeases) {
  auto robot = Campus();
  EXPECT_EQ(robot->access().Login("user", "wrong").status().code(),
            absl::StatusCode::kUnauthenticated);
  absl::StatusOr<std::string> token = robot->access().Login("user", "password");
  ASSERT_TRUE(token.ok());
  EXPECT_TRUE(robot->access().TokenValid(*token));
  EXPECT_FALSE(robot->access().TokenValid("forged"));
  EXPECT_TRUE(robot->access().Refresh(*token).ok());

  absl::StatusOr<SimLease> lease = robot->access().AcquireLease("body", "client-a", false);
  ASSERT_TRUE(lease.ok());
  EXPECT_EQ(robot->access().CheckLease(*lease), LeaseCheck::kOk);
  EXPECT_EQ(robot->access().AcquireLease("body", "client-b", false).status().code(),
            absl::StatusCode::kAlreadyExists);
  absl::StatusOr<SimLease> taken = robot->access().AcquireLease("body", "client-b", true);
  ASSERT_TRUE(taken.ok());
  EXPECT_EQ(robot->access().CheckLease(*lease), LeaseCheck::kOlder);
  EXPECT_EQ(robot->access().CheckLease(*taken), LeaseCheck::kOk);
  SimLease forged = *taken;
  forged.epoch = "other";
  EXPECT_EQ(robot->access().CheckLease(forged), LeaseCheck::kWrongEpoch);
  EXPECT_EQ(robot->access().ReturnLease(*taken), LeaseCheck::kOk);
  EXPECT_EQ(robot->access().CheckLease(*taken), LeaseCheck::kRevoked);
  // One epoch for the lease service's lifetime; a lease acquired again is newer than every old one.
  absl::StatusOr<SimLease> again = robot->access().AcquireLease("body", "client-a", false);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->epoch, lease->epoch);
  EXPECT_GT(again->sequence.front(), taken->sequence.front());
  EXPECT_EQ(robot->access().CheckLease(*taken), LeaseCheck::kOlder);
  EXPECT_EQ(robot->access().AcquireLease("tail", "x", false).status().code(),
            absl::StatusCode::kInvalidArgument);
  // As BD's lease service: AcquireLease is for a resource without an owner — its own holder
  // included.
  EXPECT_EQ(robot->access().AcquireLease("body", "client-a", false).status().code(),
            absl::StatusCode::kAlreadyExists);
}

TEST(SimRobotTest, SubResourcesAndSubLeases) {
  auto robot = Campus();
  SimAccess& access = robot->access();
  absl::StatusOr<SimLease> body = access.AcquireLease("body", "a", false);
  ASSERT_TRUE(body.ok());
  // The body lease owns every part; a part of it cannot be acquired from under it.
  EXPECT_EQ(access.AcquireLease("gripper", "b", false).status().code(),
            absl::StatusCode::kAlreadyExists);
  // Sub-leases, as BD's SDK sends them: [n, 0], then [n, 1]; an older one is refused after.
  SimLease sub = *body;
  sub.sequence.push_back(0);
  EXPECT_EQ(access.CheckLease(sub), LeaseCheck::kOk);
  SimLease newer = sub;
  newer.sequence.back() = 1;
  EXPECT_EQ(access.CheckLease(newer), LeaseCheck::kOk);
  EXPECT_EQ(access.CheckLease(sub), LeaseCheck::kOlder);
  EXPECT_EQ(access.CheckLease(*body), LeaseCheck::kOlder);
  // Another client takes only the arm: the body lease no longer owns all of the robot, the
  // mobility part of it still works, and the list shows who holds what.
  absl::StatusOr<SimLease> arm = access.AcquireLease("full-arm", "b", true);
  ASSERT_TRUE(arm.ok());
  EXPECT_EQ(access.CheckLease(newer), LeaseCheck::kOlder);
  SimLease legs = newer;
  legs.resource = "mobility";
  EXPECT_EQ(access.CheckLease(legs), LeaseCheck::kOk);
  std::map<std::string, std::string> owners;
  for (const SimAccess::ResourceLease& r : access.ListLeases())
    owners[r.resource] = r.lease.has_value() ? r.lease->owner : "";
  EXPECT_EQ(owners["body"], "");  // no single owner any more
  EXPECT_EQ(owners["mobility"], "a");
  EXPECT_EQ(owners["full-arm"], "b");
  EXPECT_EQ(owners["gripper"], "b");
}

TEST(SimRobotTest, ALeaseNotRetainedGoesStale) {
  SimConfig config;
  config.lease_timeout = absl::Milliseconds(50);
  auto robot = Campus(config);
  absl::StatusOr<SimLease> lease = robot->access().AcquireLease("body", "a", false);
  ASSERT_TRUE(lease.ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  // Stale: another client may acquire it, and then the old owner's lease is older; until then
  // its owner could have gone on using it.
  bool stale = false;
  for (const SimAccess::ResourceLease& r : robot->access().ListLeases())
    if (r.resource == "body") stale = r.stale;
  EXPECT_TRUE(stale);
  ASSERT_TRUE(robot->access().AcquireLease("body", "b", false).ok());
  EXPECT_EQ(robot->access().CheckLease(*lease), LeaseCheck::kOlder);
}

TEST(SimRobotTest, InjectedFaultsSurfaceAsStatuses) {
  auto robot = Campus();
  ASSERT_TRUE(robot->Reset(std::nullopt, 1, "ts1").ok());
  ASSERT_TRUE(robot->PowerOn().ok() && robot->Stand().ok());
  SimFaults faults;
  faults.navigation_failure_rate = 1.0;
  faults.image_error_rate = 1.0;
  robot->SetFaults(faults, std::nullopt);
  absl::StatusOr<uint32_t> id = robot->NavigateTo("hs4");
  ASSERT_TRUE(id.ok());
  MotionFeedback feedback = robot->NavigationFeedback(*id);
  EXPECT_EQ(feedback.status, MotionStatus::kFailed);
  EXPECT_EQ(feedback.failure, MotionFailure::kStuck);
  EXPECT_GT(robot->Truth().odometer_m, 0);
  EXPECT_NE(robot->current_waypoint(), "hs4");
  EXPECT_EQ(robot->CaptureHand().status().code(), absl::StatusCode::kUnavailable);
  faults = SimFaults{};
  faults.estop = true;
  robot->SetFaults(faults, std::nullopt);
  EXPECT_EQ(robot->PowerOn().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(robot->NavigateTo("hs4").status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(SimRobotTest, PlacedObjectsAreSeenAndRemovable) {
  auto robot = Campus();
  ASSERT_TRUE(robot->PlaceObject({"nails", "ts2", {6.2, 28.6, 0.8}, 200}).ok());
  EXPECT_EQ(robot->PlaceObject({"bad", "nowhere", {0, 0, 0}, 1}).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(robot->Truth().objects.back().label, "nails");
  EXPECT_EQ(*robot->RemoveObject("nails"), 1);
  EXPECT_EQ(*robot->RemoveObject("nails"), 0);
  EXPECT_EQ(robot->RemoveObject("").status().code(), absl::StatusCode::kInvalidArgument);
  // A marker names one label, and an object lies on the farm.
  ASSERT_TRUE(robot->PlaceObject({"nails", "ts2", {6.2, 28.6, 0.8}, 200}).ok());
  EXPECT_TRUE(robot->PlaceObject({"nails", "ts2", {6.0, 28.6, 0.8}, 200}).ok());
  EXPECT_THAT(std::string(robot->PlaceObject({"bucket", "ts2", {6.2, 28.0, 0}, 200}).message()),
              HasSubstr("already names \"nails\""));
  EXPECT_THAT(std::string(robot->PlaceObject({"bucket", "", {1e12, 0, 0}, 201}).message()),
              HasSubstr("from the nearest waypoint"));
}

}  // namespace
}  // namespace losae::sim

namespace losae::sim {
namespace {

TEST(SimRobotTest, AWaypointWithNoPathIsATypedRefusal) {
  absl::StatusOr<world::World> world = world::ParseWorld(R"({
    "name": "island",
    "waypoints": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 3, "y": 0},
                  {"id": "c", "x": 40, "y": 40}],
    "edges": [{"from": "a", "to": "b"}],
    "objects": [{"label": "bucket", "waypoint": "b", "x": 3.5, "y": 0.5, "z": 0.2}]
  })");
  ASSERT_TRUE(world.ok()) << world.status();
  absl::StatusOr<std::unique_ptr<SimRobot>> robot = SimRobot::Create(*world, {});
  ASSERT_TRUE(robot.ok()) << robot.status();
  AllowMotorPower(robot->get());
  ASSERT_TRUE((*robot)->Reset(std::nullopt, 1, "a").ok());
  (void)(*robot)->LocalizeNear("a", 1.0);
  ASSERT_TRUE((*robot)->PowerOn().ok() && (*robot)->Stand().ok());
  absl::StatusOr<uint32_t> cut_off = (*robot)->NavigateTo("c");
  ASSERT_FALSE(cut_off.ok());
  EXPECT_EQ(MotionFailureOf(cut_off.status()), MotionFailure::kNoPath) << cut_off.status();
  EXPECT_STREQ(MotionFailureText(MotionFailure::kNoPath), "no path");
  // Any other refusal carries no motion failure.
  EXPECT_EQ(MotionFailureOf(absl::FailedPreconditionError("estopped")), MotionFailure::kNone);
  ASSERT_TRUE((*robot)->NavigateTo("b").ok());
}

TEST(SimRobotTest, MotorPowerNeedsACheckedInEstopEndpointAndIsCutWhenCheckInsStop) {
  auto world =
      world::LoadWorldFile(std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json");
  SimConfig config;
  config.time_scale = 1;  // real time: a motion under way when the estop cuts
  auto robot = *SimRobot::Create(*world, config);
  ASSERT_TRUE(robot->LocalizeAtFiducial().ok());
  // Out of the box: no endpoint, no power, and the refusal says what to do.
  absl::Status refused = robot->PowerOn();
  EXPECT_EQ(refused.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.message()), HasSubstr("no estop endpoint is configured"));
  EXPECT_EQ(robot->EstopState().level, EstopLevel::kCut);
  // A registered endpoint that has not checked in at "none" still holds the robot.
  EstopConfigSpec active;
  ASSERT_EQ(robot->SetEstopConfig("wrong id", {}, &active), EstopSetResult::kInvalidId);
  ASSERT_EQ(robot->SetEstopConfig(active.unique_id,
                                  {{"PDB_rooted", "tablet", "", absl::Milliseconds(300), {}}},
                                  &active),
            EstopSetResult::kOk);
  EstopEndpointSpec registered;
  ASSERT_EQ(robot->estop().Register(active.unique_id, {"PDB_rooted", "", "", {}, {}},
                                    active.endpoints[0], absl::Now(), &registered),
            EstopRegisterResult::kOk);
  EXPECT_THAT(std::string(robot->PowerOn().message()), HasSubstr("has not checked in"));
  uint64_t challenge = 0;
  ASSERT_EQ(robot->estop().CheckIn(registered.unique_id, 0, 0, EstopLevel::kCut, absl::Now(),
                                   &challenge),
            EstopCheckInResult::kIncorrectChallengeResponse);
  // A wrong answer to the challenge is refused and does not count as a check-in.
  uint64_t next = 0;
  EXPECT_EQ(robot->estop().CheckIn(registered.unique_id, challenge, challenge, EstopLevel::kNone,
                                   absl::Now(), &next),
            EstopCheckInResult::kIncorrectChallengeResponse);
  EXPECT_EQ(robot->estop().CheckIn(registered.unique_id, next, ~next, EstopLevel::kNone,
                                   absl::Now(), &challenge),
            EstopCheckInResult::kOk);
  ASSERT_TRUE(robot->PowerOn().ok());
  ASSERT_TRUE(robot->Stand().ok());
  // The configuration cannot change under running motors.
  EXPECT_EQ(robot->SetEstopConfig(robot->estop().config().unique_id, {}, &active),
            EstopSetResult::kMotorsOn);
  // The last check-in, right before the walk starts: the cut comes 0.3 s into it.
  ASSERT_EQ(robot->estop().CheckIn(registered.unique_id, challenge, ~challenge, EstopLevel::kNone,
                                   absl::Now(), &challenge),
            EstopCheckInResult::kOk);
  absl::StatusOr<uint32_t> walk = robot->NavigateTo("hs4");
  ASSERT_TRUE(walk.ok()) << walk.status();
  // No more check-ins: at the timeout the motors are cut and the walk stops where it was then,
  // whether anyone asks in between or not.
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  const GroundTruth cut = robot->Truth();
  EXPECT_FALSE(cut.motors_on);
  EXPECT_LT(cut.odometer_m, 0.45);  // ~0.3 s of walking at 1 m/s
  EXPECT_GT(cut.odometer_m, 0.15);
  const MotionFeedback feedback = robot->NavigationFeedback(*walk);
  EXPECT_EQ(feedback.status, MotionStatus::kFailed);
  EXPECT_EQ(feedback.failure, MotionFailure::kEstopped);
  const EstopStatus status = robot->EstopState();
  EXPECT_EQ(status.level, EstopLevel::kCut);
  EXPECT_THAT(status.details, HasSubstr("missed its check-in"));
  ASSERT_EQ(status.endpoints.size(), 1u);
  EXPECT_GT(*status.endpoints[0].since_valid_check_in, absl::Milliseconds(500));
  EXPECT_FALSE(robot->PowerOn().ok());
  // Checking in again allows power again (the motors stay off until asked).
  EXPECT_EQ(robot->estop().CheckIn(registered.unique_id, challenge, ~challenge, EstopLevel::kNone,
                                   absl::Now(), &challenge),
            EstopCheckInResult::kOk);
  EXPECT_FALSE(robot->Truth().motors_on);
  EXPECT_TRUE(robot->PowerOn().ok());
  // A reboot forgets the registration: the endpoint must register again.
  robot->Reboot();
  EXPECT_EQ(robot->estop().CheckIn(registered.unique_id, challenge, ~challenge, EstopLevel::kNone,
                                   absl::Now(), &challenge),
            EstopCheckInResult::kEndpointUnknown);
  EXPECT_FALSE(robot->PowerOn().ok());
}

TEST(SimRobotTest, AMotionStopsAtItsEndTimeWithoutAnyoneAsking) {
  SimConfig config;
  config.time_scale = 1;
  std::unique_ptr<SimRobot> robot = Campus(config);
  ASSERT_TRUE(robot->PowerOn().ok() && robot->Stand().ok());
  absl::StatusOr<uint32_t> walk = robot->NavigateTo("hs4", absl::Now() + absl::Milliseconds(300));
  ASSERT_TRUE(walk.ok()) << walk.status();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_LT(robot->Truth().odometer_m, 0.45);
  EXPECT_EQ(robot->NavigationFeedback(*walk).failure, MotionFailure::kTimedOut);
  // An ended command cannot be renewed, nor an unknown one; one under way can.
  EXPECT_EQ(robot->RenewMotion(*walk, absl::InfiniteFuture()).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(robot->RenewMotion(9999, absl::InfiniteFuture()).code(), absl::StatusCode::kNotFound);
  absl::StatusOr<uint32_t> side = robot->WalkTo({robot->body().x + 5, robot->body().y, 0},
                                                absl::Now() + absl::Milliseconds(200));
  ASSERT_TRUE(side.ok());
  EXPECT_TRUE(robot->RenewMotion(*side, absl::Now() + absl::Milliseconds(400)).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const MotionFeedback stepped = robot->WalkFeedback(*side);
  EXPECT_EQ(stepped.failure, MotionFailure::kTimedOut);
  EXPECT_NEAR(stepped.remaining_m, 4.6, 0.12);  // ~0.4 s walked of 5 m
}

TEST(SimRobotTest, CommandRecordsKeepOnlyTheNewest) {
  std::map<uint32_t, int> by_id;
  for (uint32_t id = 1; id <= kKeptCommands + 10; ++id) {
    by_id[id] = 0;
    KeepNewestCommands(by_id);
  }
  EXPECT_EQ(by_id.size(), kKeptCommands);
  EXPECT_EQ(by_id.begin()->first, 11u);
  EXPECT_EQ(by_id.rbegin()->first, kKeptCommands + 10);
}

// Two robots on one farm: each its own pose, odometer and serial; the objects are the farm's —
// placed or taken away through one robot, the same for the other, and the hammer robot 0 grasps
// is gone from where robot 1 would see it.
TEST(SimRobotTest, AFleetSharesTheFarmsObjectsAndNothingElse) {
  auto world =
      world::LoadWorldFile(std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json");
  ASSERT_TRUE(world.ok()) << world.status();
  absl::StatusOr<std::vector<std::unique_ptr<SimRobot>>> fleet =
      SimRobot::CreateFleet(*world, {}, {"ts2", "hs4"});
  ASSERT_TRUE(fleet.ok()) << fleet.status();
  SimRobot* a = (*fleet)[0].get();
  SimRobot* b = (*fleet)[1].get();
  EXPECT_EQ(a->current_waypoint(), "ts2");
  EXPECT_EQ(b->current_waypoint(), "hs4");
  EXPECT_EQ(a->serial_number(), "LOSAE-SIM-0001");
  EXPECT_EQ(b->serial_number(), "LOSAE-SIM-0002");
  auto has = [](SimRobot* robot, const std::string& label) {
    for (const SimObject& o : robot->Truth().objects)
      if (o.label == label) return true;
    return false;
  };
  SimObject bucket;
  bucket.label = "blue bucket";
  bucket.waypoint_id = "hs4";
  bucket.position = {world->waypoints.front().x + 1, world->waypoints.front().y, 0.2};
  ASSERT_TRUE(a->PlaceObject(bucket).ok());
  EXPECT_TRUE(has(b, "blue bucket"));
  EXPECT_EQ(*b->RemoveObject("blue bucket"), 1);
  EXPECT_FALSE(has(a, "blue bucket"));

  // Robot 0 walks and grasps the hammer; robot 1 stays where it was, and the hammer is no
  // longer on the farm for it.
  for (SimRobot* robot : {a, b}) {
    ASSERT_TRUE(robot->LocalizeAtFiducial().ok());
    AllowMotorPower(robot);
  }
  ASSERT_TRUE(a->PowerOn().ok());
  ASSERT_TRUE(a->SetHandPose({0.2, -0.3, 1.3}, 0, 0).ok());
  ASSERT_TRUE(a->PointCameraAt({6.4, 28.4, 0.95}).ok());
  absl::StatusOr<Capture> capture = a->CaptureHand();
  ASSERT_TRUE(capture.ok());
  double u = 0, v = 0;
  ASSERT_TRUE(Project(capture->camera, capture->camera_pose, {6.4, 28.4, 0.95}, &u, &v));
  absl::StatusOr<uint32_t> pick = a->PickAtPixel(*capture, u, v);
  ASSERT_TRUE(pick.ok());
  ASSERT_EQ(a->PickFeedback(*pick).status, MotionStatus::kReached);
  EXPECT_EQ(a->Truth().held_object, "hammer");
  EXPECT_EQ(b->Truth().held_object, "");
  EXPECT_FALSE(has(b, "hammer"));
  EXPECT_EQ(b->current_waypoint(), "hs4");
  EXPECT_EQ(b->Truth().odometer_m, 0);

  // Staging the farm anew through robot 1 puts the hammer back for both.
  ASSERT_TRUE(b->Reset(std::nullopt, 2, "hs4").ok());
  EXPECT_TRUE(has(a, "hammer"));
  EXPECT_EQ(a->Truth().held_object, "");
  EXPECT_EQ(SimRobot::CreateFleet(*world, {}, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace losae::sim
