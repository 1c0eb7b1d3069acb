// A fleet search's split: which robot searches which waypoints, so that the target is expected to
// be found soonest. Pure: the map, the belief over its waypoints and where each robot stands in,
// one share per robot out.
#ifndef LOSAE_SERVICES_FLEET_CORE_FLEET_SPLIT_H_
#define LOSAE_SERVICES_FLEET_CORE_FLEET_SPLIT_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/search/time_left.h"
#include "common/world/graph.h"

namespace losae::fleet {

// How a robot's stops are priced: walking at time.walk_speed_mps, a scan of a stop
// time.scan_seconds_per_stop + time.scan_seconds_per_object per remembered object, a look round
// at a place where nothing is remembered look_around_seconds.
struct RobotPace {
  search::TimeModel time;
  double look_around_seconds = 0;

  absl::Status Validate() const;
};
// A robot priced by `time`, its look round that of search::LookGeometry's defaults (the
// orchestrators' documented ones): for a robot that did not say how it prices its work.
RobotPace DefaultPace(const search::TimeModel& time);

struct SplitRobot {
  std::string name;
  std::string waypoint_id;  // where it stands
  // Its own pace (GetRobotStatus: learned from its work); unset: SplitInput.pace.
  std::optional<RobotPace> pace;
};

struct SplitInput {
  const world::WaypointGraph* graph = nullptr;  // not owned
  // The waypoints to search (each once); every one on the graph.
  std::vector<std::string> waypoints;
  // The chance the target is at each waypoint (need not sum to 1; absent = 0) and how many
  // remembered objects a stop there looks at (absent = 0: a look round).
  std::map<std::string, double> probability;
  std::map<std::string, int> objects;
  std::vector<SplitRobot> robots;
  // The pace of a robot that has none of its own.
  RobotPace pace = DefaultPace(search::TimeModel());
  // An orchestrator plans a share from its remembered places first: when there are at least as
  // many remembered waypoints as robots, every share holds one.
  bool remembered_in_every_share = true;
};

struct Share {
  std::string robot;
  // In the order the split priced them (the robot's orchestrator orders its share itself).
  std::vector<std::string> waypoints;
  double seconds = 0;  // when the robot would be done with its share
};

struct Split {
  // One per robot, in SplitInput.robots' order; a robot can have none (more robots than places).
  std::vector<Share> shares;
  // Σ p · (seconds until that waypoint is searched) / Σ p over the split's waypoints: the
  // objective the split minimises greedily.
  double expected_seconds = 0;
};

// The multi-robot expected-time objective, greedily then by local search. Greedy list
// scheduling: each step gives the robot and waypoint with the most probability per second of
// completion time (the time the robot will have searched it, from the fleet's start) — a
// high-probability place near any robot first, every robot kept busy; places with no
// probability go, nearest first, to whichever robot is done soonest. Then, on maps of up to 200
// waypoints, single waypoints move between shares while that lowers the expected time (each
// share priced in the order its robot would roughly search it: the most probability per second
// of walk next). INVALID_ARGUMENT for an unknown waypoint, no robot, or a robot off the graph;
// a waypoint no robot can reach is left out of every share.
absl::StatusOr<Split> SplitSearch(const SplitInput& input);

// The expected seconds to find of `shares` walked in their order from the robots' waypoints
// (the objective above), for comparing splits; 0 when the shares hold no probability.
double ExpectedSecondsToFind(const SplitInput& input, const std::vector<Share>& shares);

}  // namespace losae::fleet

#endif  // LOSAE_SERVICES_FLEET_CORE_FLEET_SPLIT_H_
