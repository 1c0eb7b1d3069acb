// Objectives chosen by name. Route objectives (losae, expected_distance, expected_time) hand their
// leg prices to a solver; ordering rules (the paper's baselines) define the order directly.
#ifndef LOSAE_SERVICES_PLANNING_CORE_OBJECTIVE_H_
#define LOSAE_SERVICES_PLANNING_CORE_OBJECTIVE_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/world/graph.h"
#include "services/planning/core/instance.h"
#include "services/planning/core/planner.h"
#include "services/planning/core/solver.h"

namespace losae::planning {

// One stop (a waypoint with positive score) as the objectives see it.
struct StopInfo {
  std::string waypoint_id;
  int node = -1;
  std::string room;
  double similarity = 0;
  // (normalised probability, label) of the objects there.
  std::vector<std::pair<double, std::string>> objects;
};

struct OrderContext {
  const Instance& instance;
  const std::vector<StopInfo>& stops;
  const PlanQuery& query;
  const world::WaypointGraph& graph;
  const std::vector<std::string>& room_of;
  const world::ShortestPaths& from_start;
  const std::vector<world::ShortestPaths>& from_stop;
  const Solver& solver;
  const SolverOptions& solver_options;
  // Seconds each stop's scan takes (PlanParams' time model).
  const std::vector<double>& scan_seconds;
};

struct Ordering {
  std::vector<int> order;
  bool optimal = false;
  std::string solver_used;
  // The objective's own belief per stop, when it is not the object probabilities' s(w) (Room
  // Search believes its room probabilities); empty otherwise. The give-up rule follows it.
  std::vector<double> belief;
};

class Objective {
 public:
  virtual ~Objective() = default;
  virtual absl::string_view name() const = 0;
  virtual absl::StatusOr<Ordering> Order(const OrderContext& context) const = 0;
};

absl::StatusOr<std::unique_ptr<Objective>> MakeObjective(absl::string_view name,
                                                         const PlanParams& params);

}  // namespace losae::planning

#endif  // LOSAE_SERVICES_PLANNING_CORE_OBJECTIVE_H_
