// Random farm-like planning problems for property tests and benchmarks: waypoints scattered over a
// field, joined to near neighbours (connected and sparse), some paths longer than the straight line,
// objects with random probabilities on some waypoints.
#ifndef LOSAE_SERVICES_PLANNING_TESTING_RANDOM_FARM_H_
#define LOSAE_SERVICES_PLANNING_TESTING_RANDOM_FARM_H_

#include <random>
#include <vector>

#include "services/planning/core/instance.h"
#include "services/planning/core/planner.h"

namespace losae::planning::testing {

struct RandomFarm {
  PlanningGraph graph;
  PlanQuery query;
  // All-pairs geodesics by Floyd–Warshall: independent of the planner's Dijkstra.
  std::vector<std::vector<double>> distance;
  // The solver-level problem, built from `distance` the way the planner builds it (stops in
  // waypoint-id order, normalised scores).
  Instance instance;
};

// `stops` waypoints (≤ waypoints − 1) get 1–3 objects each; the start is another waypoint.
RandomFarm MakeRandomFarm(std::mt19937_64& rng, int waypoints, int stops);

}  // namespace losae::planning::testing

#endif  // LOSAE_SERVICES_PLANNING_TESTING_RANDOM_FARM_H_
