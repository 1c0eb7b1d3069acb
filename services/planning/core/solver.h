// Solvers for the visit order of a RouteObjective, chosen by name: permutation (the paper's brute
// force, reference only), exact (subset DP), heuristic (construction + local search), auto.
#ifndef LOSAE_SERVICES_PLANNING_CORE_SOLVER_H_
#define LOSAE_SERVICES_PLANNING_CORE_SOLVER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/planning/core/instance.h"

namespace losae::planning {

struct SolverOptions {
  // n! orders: 11 stops is already 40 million.
  int permutation_max_stops = 11;
  int exact_max_stops = 20;
  size_t exact_max_memory_bytes = size_t{1} << 30;
  // Hard cap on the heuristic; its rounds are otherwise bounded by count, so that a seed gives the
  // same answer whenever the cap is not reached.
  int time_budget_ms = 150;
  // The wall clock also ends the heuristic at the budget (a latency guarantee for the service).
  // Off, only the work budget does: the same plan however loaded the machine (evaluations need
  // that).
  bool stop_at_deadline = true;
  uint64_t seed = 1;
  // Perturbation rounds of the heuristic without improvement before it stops.
  int heuristic_patience = 60;

  absl::Status Validate() const;
};

struct Solution {
  std::vector<int> order;
  double cost = 0;
  bool optimal = false;
  std::string solver;
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual absl::string_view name() const = 0;
  virtual absl::StatusOr<Solution> Solve(const Instance& instance, const RouteObjective& objective,
                                         const SolverOptions& options) const = 0;
};

// "permutation", "exact", "heuristic", "auto"; INVALID_ARGUMENT naming the choices otherwise.
absl::StatusOr<std::unique_ptr<Solver>> MakeSolver(absl::string_view name);
std::vector<std::string> SolverNames();

// Memory the exact solver needs for n stops (cost table and back-pointers).
size_t ExactSolverBytes(int n);

}  // namespace losae::planning

#endif  // LOSAE_SERVICES_PLANNING_CORE_SOLVER_H_
