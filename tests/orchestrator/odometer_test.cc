#include "services/orchestrator/core/odometer.h"

#include <cmath>

#include "gtest/gtest.h"

namespace losae::orchestrator {
namespace {

// A reading: the body at map (x, y); odometry is the map seen from `odom_origin` turned by
// `odom_yaw` (where the odom frame started at boot).
spot::RobotStatus At(double x, double y, double odom_origin_x = 0, double odom_yaw = 0) {
  spot::RobotStatus s;
  s.localized = true;
  s.map_pose = {x, y, 0};
  const double c = std::cos(-odom_yaw), n = std::sin(-odom_yaw);
  const double dx = x - odom_origin_x;
  s.odom_pose = {c * dx - n * y, n * dx + c * y, -odom_yaw};
  return s;
}

const WalkOdometer::Corner kA = {"a", 10, 0}, kB = {"b", 10, 10};
// start (0, 0) → corner a (10, 0) → goal b (10, 10)
std::vector<WalkOdometer::Corner> Ahead() { return {kA, kB}; }

TEST(WalkOdometerTest, DenseReadingsFollowThePathTheRobotWalked) {
  WalkOdometer odometer(At(0, 0), Ahead());
  for (int i = 1; i <= 10; ++i) odometer.Reading(At(i, 0), {kA, kB});
  for (int i = 1; i <= 9; ++i) odometer.Reading(At(10, i), {kB});
  odometer.End(At(10, 10), /*arrived=*/true);
  EXPECT_NEAR(odometer.walked_m(), 20.0, 1e-9);
}

TEST(WalkOdometerTest, SparseReadingsGoThroughTheCornersPassedBetweenThem) {
  // One reading past the corner: the chord (0,0)-(10,5) would give 11.2 m for the first 15.
  WalkOdometer odometer(At(0, 0), Ahead());
  odometer.Reading(At(10, 5), {kB});
  EXPECT_NEAR(odometer.walked_m(), 15.0, 1e-9);
  odometer.End(At(10, 10), true);
  EXPECT_NEAR(odometer.walked_m(), 20.0, 1e-9);

  // No reading at all: arriving passes every corner.
  WalkOdometer unread(At(0, 0), Ahead());
  unread.End(At(10, 10), true);
  EXPECT_NEAR(unread.walked_m(), 20.0, 1e-9);
}

TEST(WalkOdometerTest, CountsInTheOdomFrameWhereverItStarted) {
  // The odom frame 37 m off and turned by 0.8 rad: the same walk, the same distance.
  WalkOdometer odometer(At(0, 0, 37, 0.8), Ahead());
  odometer.Reading(At(10, 5, 37, 0.8), {kB});
  odometer.End(At(10, 10, 37, 0.8), true);
  EXPECT_NEAR(odometer.walked_m(), 20.0, 1e-9);
}

TEST(WalkOdometerTest, ADetourCountsAsWalked) {
  // Round an obstacle on the first leg: out to (5, 3) and back, 2 × √34 instead of 10.
  WalkOdometer odometer(At(0, 0), Ahead());
  odometer.Reading(At(5, 3), {kA, kB});
  odometer.Reading(At(10, 0), {kB});
  odometer.End(At(10, 10), true);
  EXPECT_NEAR(odometer.walked_m(), 2 * std::sqrt(34.0) + 10, 1e-9);
}

TEST(WalkOdometerTest, AnotherRouteThanExpectedIsFollowedFromTheFeedback) {
  // Expected through a; GraphNav goes through c (0, 10) instead: the first step is the straight
  // one, then c's corner counts.
  const WalkOdometer::Corner c = {"c", 0, 10};
  WalkOdometer odometer(At(0, 0), Ahead());
  odometer.Reading(At(0, 2), {c, kB});
  EXPECT_NEAR(odometer.walked_m(), 2.0, 1e-9);
  odometer.Reading(At(5, 10), {kB});
  EXPECT_NEAR(odometer.walked_m(), 2.0 + 8.0 + 5.0, 1e-9);
  odometer.End(At(10, 10), true);
  EXPECT_NEAR(odometer.walked_m(), 20.0, 1e-9);
}

TEST(WalkOdometerTest, AStoppedWalkCountsOnlyWhatWasWalked) {
  WalkOdometer odometer(At(0, 0), Ahead());
  odometer.Reading(At(6, 0), {kA, kB});
  odometer.End(At(7, 0), /*arrived=*/false);
  EXPECT_NEAR(odometer.walked_m(), 7.0, 1e-9);
}

TEST(WalkOdometerTest, ANewOdomFrameAfterARebootIsNotAStep) {
  WalkOdometer odometer(At(0, 0), Ahead());
  odometer.Reading(At(4, 0), {kA, kB});
  // Rebooted: odometry starts again 80 m away; GraphNav says the robot moved 1 m.
  odometer.Reading(At(5, 0, 80), {kA, kB});
  EXPECT_NEAR(odometer.walked_m(), 4.0, 1e-9);
  // From there on, steps count in the new frame.
  odometer.Reading(At(8, 0, 80), {kA, kB});
  EXPECT_NEAR(odometer.walked_m(), 7.0, 1e-9);
}

TEST(WalkOdometerTest, DriftWithinAFewPercentStillCounts) {
  // Odometry 2 % long: the step counts as odometry says.
  WalkOdometer odometer(At(0, 0), {});
  spot::RobotStatus end = At(10, 0);
  end.odom_pose.x = 10.2;
  odometer.End(end, true);
  EXPECT_NEAR(odometer.walked_m(), 10.2, 1e-9);
}

}  // namespace
}  // namespace losae::orchestrator
