// Search-order planning on the waypoint graph (paper eq. 2 and 3, the baselines, and the expected
// search distance). Pure: no gRPC or proto types.
#ifndef LOSAE_SERVICES_PLANNING_CORE_PLANNER_H_
#define LOSAE_SERVICES_PLANNING_CORE_PLANNER_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/search/look_plan.h"
#include "common/search/time_left.h"
#include "common/world/graph.h"
#include "services/planning/core/solver.h"

namespace losae::planning {

// The product's default search: the order that minimises the expected time until the target is
// found (walk + scan, the detector's misses). Chosen by measurement (README, "Planning").
inline constexpr char kDefaultObjective[] = "expected_time";

struct ObjectScore {
  std::string label;
  std::string waypoint_id;
  // p(target | this object); need not be normalised.
  double probability = 0;
};

struct RoomProbability {
  std::string name;
  double probability = 0;
};

struct PlanParams {
  // λ of eq. 3.
  double score_weight = 1.0;
  // Give-up rule: stop once the visited stops hold this much probability.
  double stop_mass = 0.95;
  // Heuristic budget; 0 = the planner's default.
  int time_budget_ms = 0;
  uint64_t seed = 1;
  // The time model of expected_time (and of every plan's expected_seconds): a stop costs its walk
  // at walk_speed_mps plus its scan, scan_seconds_per_stop + scan_seconds_per_object per remembered
  // object there; the detector misses a present target with probability miss_rate. Spot walks
  // about 1 m/s on a farm track; an object's scan is priced at 6 s (search::TimeModel's
  // defaults, which these are taken from, say why not at the 16 s its views take).
  double walk_speed_mps = search::TimeModel{}.walk_speed_mps;
  double scan_seconds_per_stop = search::TimeModel{}.scan_seconds_per_stop;
  double scan_seconds_per_object = search::TimeModel{}.scan_seconds_per_object;
  double miss_rate = search::TimeModel{}.miss_rate;

  absl::Status Validate() const;
  // The search's time model these params carry (a plan has no find to price: find_seconds stays
  // the model's default).
  search::TimeModel time_model() const {
    search::TimeModel model;
    model.walk_speed_mps = walk_speed_mps;
    model.scan_seconds_per_stop = scan_seconds_per_stop;
    model.scan_seconds_per_object = scan_seconds_per_object;
    model.miss_rate = miss_rate;
    return model;
  }
  // A stop's scan under this time model, with `objects` remembered there: the search's one price
  // of a scan (common/search/look_plan.h).
  double ScanSeconds(int objects) const { return search::ScanSeconds(time_model(), objects); }
};

// Limits that keep any request bounded in time and memory.
struct PlannerConfig {
  int max_waypoints = 100000;
  int max_stops = 2000;
  // (stops + 1) Dijkstra runs over the graph: bound their total size.
  double max_dijkstra_work = 4e8;
  SolverOptions solver;

  absl::Status Validate() const;
};

struct PlanQuery {
  std::string start_waypoint_id;
  std::vector<ObjectScore> objects;
  // kDefaultObjective when empty; ObjectiveNames() lists them all.
  std::string objective = kDefaultObjective;
  // auto | exact | heuristic | permutation (ignored by the ordering rules)
  std::string solver = "auto";
  PlanParams params;
  // room_search only.
  std::vector<RoomProbability> rooms;
  std::vector<std::pair<std::string, double>> similarity;
};

struct PlannedStop {
  std::string waypoint_id;
  // Normalised s(w) (eq. 2); for room_search, its room's probability shared by the room's stops.
  double score = 0;
  double cumulative_probability = 0;
  double leg_distance = 0;
  double cumulative_distance = 0;
  // From the previous stop (or the start) to this stop, both included.
  std::vector<std::string> route;
  // Labels seen at this stop, most probable first.
  std::vector<std::string> labels;
};

struct Plan {
  std::vector<PlannedStop> stops;
  // eq. 3 cost and expected search distance of this order, whatever the objective.
  double cost = 0;
  double expected_distance = 0;
  // Expected seconds until the target is found under the time model of PlanParams (a target the
  // stops do not hold counts as found after the last one), whatever the objective.
  double expected_seconds = 0;
  // First index into stops whose cumulative probability reaches stop_mass; -1 with no stops.
  int give_up_index = -1;
  std::string objective;
  std::string solver_used;
  bool optimal = false;
  double solve_seconds = 0;
  // Stops that cannot be reached from the start: listed, left out of the plan.
  std::vector<std::string> unreachable_waypoint_ids;
};

// The graph's waypoints with their rooms (for room_search), validated once and reusable.
struct PlanningGraph {
  world::WaypointGraph graph;
  std::vector<std::string> room_of;  // indexed by node; "" = no room
};

absl::StatusOr<PlanningGraph> MakePlanningGraph(std::vector<world::GraphNodeSpec> waypoints,
                                                const std::vector<world::GraphEdgeSpec>& edges,
                                                std::vector<std::string> rooms,
                                                const PlannerConfig& config);

class Planner {
 public:
  explicit Planner(PlannerConfig config = {}) : config_(std::move(config)) {}
  const PlannerConfig& config() const { return config_; }

  // INVALID_ARGUMENT names the bad field: unknown start/object waypoint, bad probability, all-zero
  // scores, unknown objective or solver, too large a problem.
  absl::StatusOr<Plan> PlanSearch(const PlanningGraph& graph, const PlanQuery& query) const;

 private:
  PlannerConfig config_;
};

std::vector<std::string> ObjectiveNames();

// Whether the objective prices each stop by its probability (expected_time, expected_distance), so
// a plan may send the robot back to a stop searched in vain when what the detector may have missed
// there outweighs the walk; the others visit every planned stop whatever its probability.
bool WeighsStopsByProbability(absl::string_view objective);

// The heuristic's budget for a call: the one asked for (0 = `default_ms`), cut to 80 % of the time
// left before the caller's deadline (at least 1 ms). Saturates: a call without a deadline
// (time_point::max()) keeps the budget asked for. A negative request stays negative, for
// validation to refuse.
int BudgetWithinDeadlineMs(int requested_ms, int default_ms,
                           std::chrono::system_clock::time_point deadline,
                           std::chrono::system_clock::time_point now);

}  // namespace losae::planning

#endif  // LOSAE_SERVICES_PLANNING_CORE_PLANNER_H_
