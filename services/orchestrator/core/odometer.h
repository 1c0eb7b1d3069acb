// The distance a walk covered, from odometry, as a real robot measures it: the body's odom
// positions read during the walk, joined through the waypoints GraphNav reports passed between two
// readings (a corner that sparse readings would cut). A detour shows as the readings follow it; the
// map's route length would not. A step whose odometry disagrees with GraphNav's localization by far
// more than drift (the robot rebooted: a new odom frame) is left out. Pure: readings in, metres
// out.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_ODOMETER_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_ODOMETER_H_

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "common/geometry/se3.h"
#include "common/spot_client/robot.h"

namespace losae::orchestrator {

class WalkOdometer {
 public:
  // A waypoint the walk goes through, in the map frame.
  struct Corner {
    std::string waypoint_id;
    double x = 0;
    double y = 0;
  };
  // The walk starts at this reading, to pass `ahead` in order (the goal last; empty for a straight
  // walk).
  WalkOdometer(const spot::RobotStatus& start, std::vector<Corner> ahead);

  // A reading during the walk; `remaining` lists the waypoints GraphNav has yet to reach (the
  // navigation feedback's). When they end the route ahead, those before them were passed since
  // the last reading; when GraphNav has taken another route, the step is the straight one and
  // `remaining` becomes the route ahead.
  void Reading(const spot::RobotStatus& status, std::vector<Corner> remaining);
  // The walk ended at this reading; `arrived` when the robot reached its goal (every corner
  // passed).
  void End(const spot::RobotStatus& status, bool arrived);

  double walked_m() const { return walked_m_; }

 private:
  void StepTo(const spot::RobotStatus& status, size_t corners_passed);

  spot::RobotStatus last_;
  std::deque<Corner> ahead_;
  double walked_m_ = 0;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_ODOMETER_H_
