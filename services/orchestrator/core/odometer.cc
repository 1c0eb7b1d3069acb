#include "services/orchestrator/core/odometer.h"

#include <algorithm>
#include <cmath>

namespace losae::orchestrator {
namespace {

geometry::Vec3 OdomPosition(const spot::RobotStatus& status) {
  return {status.odom_pose.x, status.odom_pose.y, 0};
}

geometry::Vec3 MapPosition(const spot::RobotStatus& status) {
  return {status.map_pose.x, status.map_pose.y, 0};
}

double Distance(const geometry::Vec3& a, const geometry::Vec3& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace

WalkOdometer::WalkOdometer(const spot::RobotStatus& start, std::vector<Corner> ahead)
    : last_(start), ahead_(ahead.begin(), ahead.end()) {}

void WalkOdometer::Reading(const spot::RobotStatus& status, std::vector<Corner> remaining) {
  const bool ends_the_route =
      remaining.size() <= ahead_.size() &&
      std::equal(remaining.begin(), remaining.end(), ahead_.end() - remaining.size(),
                 [](const Corner& a, const Corner& b) { return a.waypoint_id == b.waypoint_id; });
  if (ends_the_route) {
    StepTo(status, ahead_.size() - remaining.size());
    return;
  }
  StepTo(status, 0);
  ahead_.assign(remaining.begin(), remaining.end());
}

void WalkOdometer::End(const spot::RobotStatus& status, bool arrived) {
  // The goal reached: the corners not yet reported passed were passed since the last reading.
  StepTo(status, arrived ? ahead_.size() : 0);
}

void WalkOdometer::StepTo(const spot::RobotStatus& status, size_t corners_passed) {
  // The corners are in the map; this reading's localization takes them into its odom frame.
  const geometry::Se3 odom_T_map = spot::MapFromOdom(status).Inverse();
  const geometry::Vec3 now = OdomPosition(status);
  double step = 0;
  geometry::Vec3 from = OdomPosition(last_);
  for (size_t i = 0; i < corners_passed; ++i) {
    const geometry::Vec3 corner = odom_T_map.Apply({ahead_[i].x, ahead_[i].y, 0});
    step += Distance(from, corner);
    from = corner;
  }
  step += Distance(from, now);
  // Odometry drifts by about 1 % of the distance; a jump far beyond that is a new odom frame.
  const double odom_moved = Distance(OdomPosition(last_), now);
  const double map_moved = Distance(MapPosition(last_), MapPosition(status));
  if (std::abs(odom_moved - map_moved) <= 0.2 * map_moved + 1.0) walked_m_ += step;
  ahead_.erase(ahead_.begin(), ahead_.begin() + static_cast<std::ptrdiff_t>(corners_passed));
  last_ = status;
}

}  // namespace losae::orchestrator
