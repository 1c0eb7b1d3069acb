// Property tests on random farm-like instances: the exact DP equals the paper's brute force, the
// reported figures equal an independent recomputation, and the heuristic stays close to exact.
#include <algorithm>
#include <map>
#include <cmath>
#include <random>
#include <string>

#include "gtest/gtest.h"
#include "services/planning/core/planner.h"
#include "services/planning/testing/random_farm.h"

namespace losae::planning {
namespace {

using testing::RandomFarm;

RandomFarm MakeFarm(std::mt19937_64& rng, int waypoints, int stops) {
  return testing::MakeRandomFarm(rng, waypoints, stops);
}

Plan MustPlan(const RandomFarm& farm, const std::string& objective, const std::string& solver) {
  PlanQuery query = farm.query;
  query.objective = objective;
  query.solver = solver;
  absl::StatusOr<Plan> plan = Planner().PlanSearch(farm.graph, query);
  EXPECT_TRUE(plan.ok()) << plan.status();
  return plan.ok() ? *plan : Plan{};
}

// Eq. 3 and the expected distance from the stop order alone, with the test's own distances and
// scores recomputed from the objects.
void ExpectFiguresMatchRecomputation(const RandomFarm& farm, const Plan& plan) {
  const world::WaypointGraph& g = farm.graph.graph;
  std::map<std::string, double> score;
  double total = 0;
  for (const ObjectScore& o : farm.query.objects) {
    score[o.waypoint_id] += o.probability;
    total += o.probability;
  }
  double cost = 0, expected = 0, walked = 0, mass = 0;
  int previous = *g.IndexOf(farm.query.start_waypoint_id);
  for (size_t i = 0; i < plan.stops.size(); ++i) {
    const PlannedStop& stop = plan.stops[i];
    const int node = *g.IndexOf(stop.waypoint_id);
    const double leg = farm.distance[previous][node];
    const double s = score[stop.waypoint_id] / total;
    walked += leg;
    mass += s;
    cost += leg - s / static_cast<double>(i + 1);
    expected += s * walked;
    EXPECT_NEAR(stop.leg_distance, leg, 1e-9);
    EXPECT_NEAR(stop.cumulative_distance, walked, 1e-9);
    EXPECT_NEAR(stop.score, s, 1e-12);
    EXPECT_NEAR(stop.cumulative_probability, std::min(1.0, mass), 1e-9);
    // The route is a real walk on the graph of the leg's length.
    ASSERT_FALSE(stop.route.empty());
    EXPECT_EQ(*g.IndexOf(stop.route.front()), previous);
    EXPECT_EQ(stop.route.back(), stop.waypoint_id);
    double route_length = 0;
    for (size_t r = 1; r < stop.route.size(); ++r) {
      const int a = *g.IndexOf(stop.route[r - 1]);
      const int b = *g.IndexOf(stop.route[r]);
      double edge = INFINITY;
      for (const world::Neighbor& nb : g.neighbors(a)) {
        if (nb.node == b) edge = nb.length;
      }
      ASSERT_LT(edge, INFINITY) << "route uses a non-edge";
      route_length += edge;
    }
    EXPECT_NEAR(route_length, leg, 1e-9);
    previous = node;
  }
  EXPECT_EQ(plan.stops.size(), score.size());
  EXPECT_NEAR(plan.cost, cost, 1e-9);
  EXPECT_NEAR(plan.expected_distance, expected, 1e-9);
}

TEST(SolverPropertyTest, ExactEqualsPermutationOnTwoHundredRandomInstances) {
  std::mt19937_64 rng(20261213);
  for (int trial = 0; trial < 200; ++trial) {
    std::uniform_int_distribution<int> stops(1, 8);
    RandomFarm farm = MakeFarm(rng, 16, stops(rng));
    for (const char* objective : {"losae", "expected_distance"}) {
      Plan exact = MustPlan(farm, objective, "exact");
      Plan brute = MustPlan(farm, objective, "permutation");
      const double exact_value = std::string(objective) == "losae" ? exact.cost
                                                                    : exact.expected_distance;
      const double brute_value = std::string(objective) == "losae" ? brute.cost
                                                                    : brute.expected_distance;
      EXPECT_NEAR(exact_value, brute_value, 1e-9) << "trial " << trial << " " << objective;
      EXPECT_TRUE(exact.optimal);
      ExpectFiguresMatchRecomputation(farm, exact);
      ExpectFiguresMatchRecomputation(farm, brute);
    }
  }
}

TEST(SolverPropertyTest, EveryObjectiveReportsFiguresThatMatchRecomputation) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    RandomFarm farm = MakeFarm(rng, 30, 10);
    for (const char* objective : {"losae", "expected_distance", "hottest_object",
                                  "hottest_waypoint"}) {
      ExpectFiguresMatchRecomputation(farm, MustPlan(farm, objective, "auto"));
    }
    ExpectFiguresMatchRecomputation(farm, MustPlan(farm, "losae", "heuristic"));
  }
}

TEST(SolverPropertyTest, HeuristicIsCloseToExactAndNeverBetter) {
  std::mt19937_64 rng(99);
  int within_one_percent = 0;
  const int trials = 30;
  for (int trial = 0; trial < trials; ++trial) {
    RandomFarm farm = MakeFarm(rng, 30, 12);
    for (const char* objective : {"expected_distance"}) {
      Plan exact = MustPlan(farm, objective, "exact");
      Plan heuristic = MustPlan(farm, objective, "heuristic");
      EXPECT_GE(heuristic.expected_distance, exact.expected_distance - 1e-9);
      EXPECT_FALSE(heuristic.optimal);
      if (heuristic.expected_distance <= exact.expected_distance * 1.01 + 1e-9) {
        ++within_one_percent;
      }
    }
  }
  EXPECT_GE(within_one_percent, trials * 9 / 10);
}

TEST(SolverPropertyTest, HeuristicIsDeterministicForASeed) {
  std::mt19937_64 rng(5);
  RandomFarm farm = MakeFarm(rng, 60, 40);
  farm.query.params.time_budget_ms = 10000;  // rounds, not the clock, end the search
  Plan first = MustPlan(farm, "expected_distance", "heuristic");
  Plan second = MustPlan(farm, "expected_distance", "heuristic");
  ASSERT_EQ(first.stops.size(), second.stops.size());
  for (size_t i = 0; i < first.stops.size(); ++i) {
    EXPECT_EQ(first.stops[i].waypoint_id, second.stops[i].waypoint_id);
  }
  EXPECT_EQ(first.expected_distance, second.expected_distance);
}

TEST(SolverPropertyTest, GeneratorInstanceMatchesThePlannersOwnCosts) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    RandomFarm farm = MakeFarm(rng, 20, 7);
    Plan plan = MustPlan(farm, "losae", "exact");
    // Map the plan back to instance indices (stops in id order) and price it independently.
    std::vector<std::string> ids;
    for (const ObjectScore& o : farm.query.objects) ids.push_back(o.waypoint_id);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<int> order;
    for (const PlannedStop& stop : plan.stops) {
      order.push_back(static_cast<int>(std::find(ids.begin(), ids.end(), stop.waypoint_id) -
                                       ids.begin()));
    }
    EXPECT_NEAR(EvaluateOrder(farm.instance, LosaeObjective(1.0), order), plan.cost, 1e-9);
  }
}

TEST(SolverPropertyTest, AutoSwitchesToHeuristicAboveTheExactLimit) {
  std::mt19937_64 rng(11);
  RandomFarm farm = MakeFarm(rng, 60, 25);
  Plan plan = MustPlan(farm, "losae", "auto");
  EXPECT_EQ(plan.solver_used, "heuristic");
  EXPECT_EQ(plan.stops.size(), 25u);
  absl::StatusOr<Plan> exact = [&] {
    PlanQuery query = farm.query;
    query.solver = "exact";
    return Planner().PlanSearch(farm.graph, query);
  }();
  EXPECT_EQ(exact.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace losae::planning
