#include "services/planning/core/planner.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::planning {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// S is the start. S-A 2, A-B 2, S-C 3, C-D 4. Geodesics: S→A 2, S→B 4, S→C 3, S→D 7, A-C 5,
// A-D 9, B-C 7, B-D 11. Rooms: A, B in "shed"; C, D in "yard".
PlanningGraph HandGraph() {
  auto graph =
      MakePlanningGraph({{"S", 0, 0}, {"A", 2, 0}, {"B", 4, 0}, {"C", 0, 3}, {"D", 0, 7}},
                        {{"S", "A", 2.0}, {"A", "B", 2.0}, {"S", "C", 3.0}, {"C", "D", 4.0}},
                        {"", "shed", "shed", "yard", "yard"}, PlannerConfig{});
  EXPECT_TRUE(graph.ok()) << graph.status();
  return *std::move(graph);
}

// s(A) = 0.1, s(B) = 0.25 + 0.15 = 0.4, s(C) = 0.2, s(D) = 0.3.
PlanQuery HandQuery(const std::string& objective) {
  PlanQuery query;
  query.start_waypoint_id = "S";
  query.objective = objective;
  query.objects = {{"rake", "A", 0.1},
                   {"hammer", "B", 0.25},
                   {"nail box", "B", 0.15},
                   {"water tap", "C", 0.2},
                   {"shovel", "D", 0.3}};
  query.rooms = {{"shed", 0.3}, {"yard", 0.7}};
  query.similarity = {{"A", 0.9}, {"B", 0.5}, {"C", 0.2}, {"D", 0.8}};
  return query;
}

std::vector<std::string> Order(const Plan& plan) {
  std::vector<std::string> ids;
  for (const PlannedStop& stop : plan.stops) ids.push_back(stop.waypoint_id);
  return ids;
}

Plan MustPlan(const PlanningGraph& graph, const PlanQuery& query) {
  absl::StatusOr<Plan> plan = Planner().PlanSearch(graph, query);
  EXPECT_TRUE(plan.ok()) << plan.status();
  return plan.ok() ? *plan : Plan{};
}

TEST(PlannerHandExampleTest, LosaeMinimisesEquationThree) {
  // Hamiltonian paths of length 15 are A,B,C,D and B,A,C,D; the score term prefers B first:
  // C(B,A,C,D) = 15 − (0.4/1 + 0.1/2 + 0.2/3 + 0.3/4) = 14.408333…
  Plan plan = MustPlan(HandGraph(), HandQuery("losae"));
  EXPECT_THAT(Order(plan), ElementsAre("B", "A", "C", "D"));
  EXPECT_NEAR(plan.cost, 15.0 - (0.4 + 0.05 + 0.2 / 3 + 0.075), 1e-12);
  EXPECT_NEAR(plan.expected_distance, 0.4 * 4 + 0.1 * 6 + 0.2 * 11 + 0.3 * 15, 1e-12);
  EXPECT_TRUE(plan.optimal);
  EXPECT_EQ(plan.solver_used, "exact");
  EXPECT_EQ(plan.objective, "losae");
}

TEST(PlannerHandExampleTest, ExpectedDistanceMinimisesTheExpectedWalk) {
  // A,B,C,D reaches its stops after 2, 4, 11, 15 m: 0.1·2 + 0.4·4 + 0.2·11 + 0.3·15 = 8.5;
  // B,A,C,D gives 8.9, C,D,A,B 11.5, A,B,D,C 10.1.
  Plan plan = MustPlan(HandGraph(), HandQuery("expected_distance"));
  EXPECT_THAT(Order(plan), ElementsAre("A", "B", "C", "D"));
  EXPECT_NEAR(plan.expected_distance, 8.5, 1e-12);
  EXPECT_NEAR(plan.cost, 15.0 - (0.1 + 0.4 / 2 + 0.2 / 3 + 0.3 / 4), 1e-12);
}

TEST(PlannerHandExampleTest, ExpectedTimeWeighsScansAndMisses) {
  // Scans: 4 s + 6 s per object (B holds two: 16 s, the others 10 s); walking 1 m/s; a miss rate
  // of 0.1 leaves 1 − 0.9·(mass searched) of each later leg to pay. B,C,D,A costs
  // 20 + 0.64·(7 + 10) + 0.46·(4 + 10) + 0.19·(9 + 10) = 40.93 s, the least of the 24 orders
  // (B,A,C,D 41.11, B,D,C,A 41.47); expected_distance's A,B,C,D costs 42.91 s.
  const auto at_six_an_object = [](PlanQuery query) {
    query.params.scan_seconds_per_object = 6;
    return query;
  };
  Plan plan = MustPlan(HandGraph(), at_six_an_object(HandQuery("expected_time")));
  EXPECT_THAT(Order(plan), ElementsAre("B", "C", "D", "A"));
  EXPECT_NEAR(plan.expected_seconds, 40.93, 1e-9);
  EXPECT_TRUE(plan.optimal);
  EXPECT_NEAR(
      MustPlan(HandGraph(), at_six_an_object(HandQuery("expected_distance"))).expected_seconds,
      42.91, 1e-9);
  // At 16 s an object (what the scan's views take) B's two cost 36 s: D (one object, 0.3) comes
  // first. D,C,B,A = 27 + 0.73·24 + 0.55·43 + 0.19·22 = 72.35 s (C,D,B,A 72.71, B,D,C,A 73.47).
  PlanQuery dearer = HandQuery("expected_time");
  dearer.params.scan_seconds_per_object = 16;
  Plan at_sixteen = MustPlan(HandGraph(), dearer);
  EXPECT_THAT(Order(at_sixteen), ElementsAre("D", "C", "B", "A"));
  EXPECT_NEAR(at_sixteen.expected_seconds, 72.35, 1e-9);
  // The default objective is expected_time.
  PlanQuery unnamed = HandQuery("");
  EXPECT_EQ(MustPlan(HandGraph(), unnamed).objective, "expected_time");
  // Without scans or misses it is the expected walk in seconds: expected_distance's order.
  PlanQuery walk_only = HandQuery("expected_time");
  walk_only.params.scan_seconds_per_stop = walk_only.params.scan_seconds_per_object = 0;
  walk_only.params.miss_rate = 0;
  walk_only.params.walk_speed_mps = 2;
  Plan walk = MustPlan(HandGraph(), walk_only);
  EXPECT_THAT(Order(walk), ElementsAre("A", "B", "C", "D"));
  EXPECT_NEAR(walk.expected_seconds, 8.5 / 2, 1e-12);
  for (auto bad : {&PlanParams::walk_speed_mps, &PlanParams::miss_rate,
                   &PlanParams::scan_seconds_per_object}) {
    PlanQuery query = HandQuery("expected_time");
    query.params.*bad = bad == &PlanParams::walk_speed_mps ? 0.0 : -1.0;
    EXPECT_EQ(Planner().PlanSearch(HandGraph(), query).status().code(),
              absl::StatusCode::kInvalidArgument);
  }
}

TEST(PlanParamsTest, TimeModelCarriesEachFieldByName) {
  // The params have no find time: the model's default stays, and the miss rate is the miss rate
  // (an aggregate in field order once put it into find_seconds).
  PlanParams params;
  params.walk_speed_mps = 0.8;
  params.scan_seconds_per_stop = 3;
  params.scan_seconds_per_object = 7;
  params.miss_rate = 0.25;
  const search::TimeModel model = params.time_model();
  EXPECT_DOUBLE_EQ(model.walk_speed_mps, 0.8);
  EXPECT_DOUBLE_EQ(model.scan_seconds_per_stop, 3);
  EXPECT_DOUBLE_EQ(model.scan_seconds_per_object, 7);
  EXPECT_DOUBLE_EQ(model.miss_rate, 0.25);
  EXPECT_DOUBLE_EQ(model.find_seconds, search::TimeModel().find_seconds);
  EXPECT_DOUBLE_EQ(params.ScanSeconds(2), 3 + 2 * 7);
}

TEST(PlannerHandExampleTest, HottestObjectSearchesAroundTheMostLikelyObject) {
  // The paper's baseline: the shovel (0.3, at D) first, then every stop by its distance from D:
  // C 4, A 9, B 11.
  Plan plan = MustPlan(HandGraph(), HandQuery("hottest_object"));
  EXPECT_THAT(Order(plan), ElementsAre("D", "C", "A", "B"));
  EXPECT_FALSE(plan.optimal);
  EXPECT_EQ(plan.solver_used, "rule");
}

TEST(PlannerHandExampleTest, HottestWaypointSearchesAroundTheMostLikelyWaypoint) {
  // s(B) = 0.4 is the highest; then from B: A 2, C 7, D 11.
  EXPECT_THAT(Order(MustPlan(HandGraph(), HandQuery("hottest_waypoint"))),
              ElementsAre("B", "A", "C", "D"));
}

TEST(PlannerHandExampleTest, ObjectOrderFollowsObjectProbabilities) {
  // shovel 0.3 (D), hammer 0.25 (B), water tap 0.2 (C), nail box 0.15 (B, seen), rake 0.1 (A).
  Plan plan = MustPlan(HandGraph(), HandQuery("object_order"));
  EXPECT_THAT(Order(plan), ElementsAre("D", "B", "C", "A"));
  EXPECT_EQ(plan.solver_used, "rule");
}

TEST(PlannerHandExampleTest, WaypointOrderFollowsWaypointScores) {
  Plan plan = MustPlan(HandGraph(), HandQuery("waypoint_order"));
  EXPECT_THAT(Order(plan), ElementsAre("B", "D", "C", "A"));
}

TEST(PlannerHandExampleTest, RoomSearchOrdersRoomsByEquationThreeThenBySimilarity) {
  // shed: A (0.9) then B (0.5), exit B; yard: D (0.8) then C (0.2), exit C.
  // shed→yard: 2 + 7 − (0.3 + 0.7/2) = 8.35; yard→shed: 3 + 5 − (0.7 + 0.3/2) = 7.15.
  Plan plan = MustPlan(HandGraph(), HandQuery("room_search"));
  EXPECT_THAT(Order(plan), ElementsAre("D", "C", "A", "B"));
  ASSERT_EQ(plan.stops.size(), 4u);
  EXPECT_DOUBLE_EQ(plan.stops[0].leg_distance, 7.0);
  EXPECT_DOUBLE_EQ(plan.stops[1].leg_distance, 4.0);
  EXPECT_DOUBLE_EQ(plan.stops[2].leg_distance, 5.0);
  EXPECT_DOUBLE_EQ(plan.stops[3].cumulative_distance, 18.0);
  EXPECT_THAT(plan.stops[2].route, ElementsAre("C", "S", "A"));
  // Room Search believes its rooms: yard 0.7 shared by D and C, shed 0.3 by A and B.
  EXPECT_DOUBLE_EQ(plan.stops[0].score, 0.35);
  EXPECT_DOUBLE_EQ(plan.stops[2].score, 0.15);
  EXPECT_DOUBLE_EQ(plan.stops[1].cumulative_probability, 0.7);
}

TEST(PlannerHandExampleTest, StopsCarryRoutesLabelsAndCumulativeFigures) {
  Plan plan = MustPlan(HandGraph(), HandQuery("losae"));
  ASSERT_EQ(plan.stops.size(), 4u);
  const PlannedStop& b = plan.stops[0];
  EXPECT_DOUBLE_EQ(b.score, 0.4);
  EXPECT_THAT(b.route, ElementsAre("S", "A", "B"));
  EXPECT_THAT(b.labels, ElementsAre("hammer", "nail box"));
  EXPECT_DOUBLE_EQ(b.leg_distance, 4.0);
  const PlannedStop& c = plan.stops[2];
  EXPECT_THAT(c.route, ElementsAre("A", "S", "C"));
  EXPECT_DOUBLE_EQ(c.cumulative_distance, 11.0);
  EXPECT_NEAR(c.cumulative_probability, 0.7, 1e-12);
  EXPECT_NEAR(plan.stops[3].cumulative_probability, 1.0, 1e-12);
  // 0.95 is first reached at the last stop.
  EXPECT_EQ(plan.give_up_index, 3);
  PlanQuery lower = HandQuery("losae");
  lower.params.stop_mass = 0.5;
  EXPECT_EQ(MustPlan(HandGraph(), lower).give_up_index, 1);  // 0.4 + 0.1
}

TEST(PlannerEdgeCaseTest, StartOnAStop) {
  PlanQuery query = HandQuery("losae");
  query.start_waypoint_id = "B";
  Plan plan = MustPlan(HandGraph(), query);
  ASSERT_FALSE(plan.stops.empty());
  EXPECT_EQ(plan.stops[0].waypoint_id, "B");
  EXPECT_DOUBLE_EQ(plan.stops[0].leg_distance, 0.0);
  EXPECT_THAT(plan.stops[0].route, ElementsAre("B"));
}

TEST(PlannerEdgeCaseTest, OneStop) {
  PlanQuery query = HandQuery("expected_distance");
  query.objects = {{"shovel", "D", 0.8}};
  Plan plan = MustPlan(HandGraph(), query);
  ASSERT_EQ(plan.stops.size(), 1u);
  EXPECT_DOUBLE_EQ(plan.stops[0].score, 1.0);  // normalised
  EXPECT_EQ(plan.give_up_index, 0);
  EXPECT_DOUBLE_EQ(plan.expected_distance, 7.0);
  EXPECT_DOUBLE_EQ(plan.cost, 7.0 - 1.0);
  EXPECT_THAT(plan.stops[0].route, ElementsAre("S", "C", "D"));
}

TEST(PlannerEdgeCaseTest, NoPositiveScoreIsRejected) {
  PlanQuery query = HandQuery("losae");
  for (ObjectScore& o : query.objects) o.probability = 0;
  absl::StatusOr<Plan> plan = Planner().PlanSearch(HandGraph(), query);
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(plan.status().message()), HasSubstr("all object probabilities are zero"));
  query.objects.clear();
  EXPECT_EQ(Planner().PlanSearch(HandGraph(), query).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PlannerEdgeCaseTest, DisconnectedStopsAreListedAndLeftOut) {
  auto graph = MakePlanningGraph({{"S", 0, 0}, {"A", 1, 0}, {"island", 9, 9}, {"far", 10, 9}},
                                 {{"S", "A", std::nullopt}, {"island", "far", std::nullopt}}, {},
                                 PlannerConfig{});
  ASSERT_TRUE(graph.ok());
  PlanQuery query;
  query.start_waypoint_id = "S";
  query.objects = {{"hammer", "A", 0.2}, {"shovel", "island", 0.5}, {"rake", "far", 0.3}};
  Plan plan = MustPlan(*graph, query);
  EXPECT_THAT(Order(plan), ElementsAre("A"));
  EXPECT_DOUBLE_EQ(plan.stops[0].score, 1.0);  // normalised over what can be reached
  EXPECT_THAT(plan.unreachable_waypoint_ids, ElementsAre("far", "island"));
  // Nothing reachable: an empty plan that says why.
  query.objects = {{"shovel", "island", 0.5}};
  Plan none = MustPlan(*graph, query);
  EXPECT_TRUE(none.stops.empty());
  EXPECT_THAT(none.unreachable_waypoint_ids, ElementsAre("island"));
  EXPECT_EQ(none.give_up_index, -1);
}

TEST(PlannerEdgeCaseTest, EqualScoresAreBrokenByWaypointId) {
  // A mirror image: m1 and m2 are equally far and equally likely.
  auto graph = MakePlanningGraph({{"S", 0, 0}, {"m2", 0, 1}, {"m1", 0, -1}},
                                 {{"S", "m2", std::nullopt}, {"S", "m1", std::nullopt}}, {},
                                 PlannerConfig{});
  ASSERT_TRUE(graph.ok());
  PlanQuery query;
  query.start_waypoint_id = "S";
  query.objects = {{"x", "m2", 0.5}, {"y", "m1", 0.5}};
  for (const char* objective :
       {"losae", "expected_distance", "hottest_object", "hottest_waypoint"}) {
    for (const char* solver : {"exact", "permutation", "heuristic"}) {
      query.objective = objective;
      query.solver = solver;
      EXPECT_THAT(Order(MustPlan(*graph, query)), ElementsAre("m1", "m2"))
          << objective << " " << solver;
    }
  }
}

TEST(PlannerValidationTest, BadInputNamesTheProblem) {
  const PlanningGraph graph = HandGraph();
  auto expect = [&](PlanQuery query, const std::string& message) {
    absl::StatusOr<Plan> plan = Planner().PlanSearch(graph, query);
    EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument) << message;
    EXPECT_THAT(std::string(plan.status().message()), HasSubstr(message));
  };
  PlanQuery query = HandQuery("losae");
  query.start_waypoint_id = "Z";
  expect(query, "start_waypoint_id \"Z\": unknown waypoint");
  query = HandQuery("losae");
  query.objects[1].waypoint_id = "Q";
  expect(query, "objects[1] (\"hammer\"): unknown waypoint \"Q\"");
  for (double bad : {-0.1, std::nan(""), static_cast<double>(INFINITY)}) {
    query = HandQuery("losae");
    query.objects[2].probability = bad;
    expect(query, "objects[2] (\"nail box\"): probability must be finite and non-negative");
  }
  query = HandQuery("shortest");
  expect(query, "unknown objective \"shortest\"");
  query = HandQuery("losae");
  query.solver = "magic";
  expect(query, "unknown solver \"magic\"");
  query = HandQuery("room_search");
  query.rooms.clear();
  expect(query, "needs room probabilities");
  query = HandQuery("room_search");
  query.rooms.push_back({"kitchen", 0.1});
  expect(query, "rooms[2] (\"kitchen\"): no waypoint is in this room");
  query = HandQuery("losae");
  query.params.stop_mass = 1.5;
  expect(query, "params.stop_mass");
  query = HandQuery("losae");
  query.params.score_weight = -1;
  expect(query, "params.score_weight");
  query = HandQuery("losae");
  query.params.score_weight = 1e300;
  expect(query, "params.score_weight must be within 0..1e6");
  // Found by tests/fuzz/plan_fuzz.cc: a finite but tiny walking speed made every leg infinite in
  // seconds, the exact solver found no order below infinity and shifted by -1.
  for (const std::string solver : {"auto", "exact", "heuristic", "permutation"}) {
    query = HandQuery("expected_time");
    query.solver = solver;
    query.params.walk_speed_mps = 1e-300;
    expect(query, "a leg of the route costs 2e+300 (limit 1e+12): waypoint coordinates, edge lengths or "
                  "the walking speed are out of range");
  }
}

TEST(PlannerValidationTest, GraphErrorsAndLimits) {
  auto duplicate = MakePlanningGraph({{"a", 0, 0}, {"a", 1, 1}}, {}, {}, PlannerConfig{});
  EXPECT_THAT(std::string(duplicate.status().message()), HasSubstr("duplicate waypoint id"));
  auto negative =
      MakePlanningGraph({{"a", 0, 0}, {"b", 1, 1}}, {{"a", "b", -3.0}}, {}, PlannerConfig{});
  EXPECT_THAT(std::string(negative.status().message()), HasSubstr("negative length"));
  auto far = MakePlanningGraph({{"a", -1e308, 0}, {"b", 1e308, 0}}, {{"a", "b", std::nullopt}}, {},
                               PlannerConfig{});
  EXPECT_THAT(std::string(far.status().message()),
              HasSubstr("edges[0] (a - b): the distance between its waypoints is not finite"));
  PlannerConfig small;
  small.max_waypoints = 2;
  auto big = MakePlanningGraph({{"a", 0, 0}, {"b", 1, 1}, {"c", 2, 2}}, {}, {}, small);
  EXPECT_THAT(std::string(big.status().message()), HasSubstr("the limit is 2"));
}

TEST(PlannerValidationTest, PermutationRefusesMoreThanElevenStops) {
  std::vector<world::GraphNodeSpec> nodes = {{"S", 0, 0}};
  std::vector<world::GraphEdgeSpec> edges;
  PlanQuery query;
  query.start_waypoint_id = "S";
  query.solver = "permutation";
  for (int i = 0; i < 12; ++i) {
    const std::string id = "w" + std::to_string(10 + i);
    nodes.push_back({id, static_cast<double>(i + 1), 0});
    edges.push_back({i == 0 ? "S" : "w" + std::to_string(9 + i), id, std::nullopt});
    query.objects.push_back({"obj", id, 1.0});
  }
  auto graph = MakePlanningGraph(nodes, edges, {}, PlannerConfig{});
  ASSERT_TRUE(graph.ok());
  absl::StatusOr<Plan> plan = Planner().PlanSearch(*graph, query);
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(plan.status().message()), HasSubstr("refuses 12 stops (limit 11)"));
  query.solver = "exact";
  EXPECT_TRUE(Planner().PlanSearch(*graph, query).ok());
}

TEST(BudgetWithinDeadlineTest, SaturatesWithoutADeadlineAndOnAnyDate) {
  using Clock = std::chrono::system_clock;
  // grpcurl sends no deadline: the server sees time_point::max(). On any date (here, 2027-01-05
  // and 2100) the budget asked for is kept, never a narrowed negative number.
  for (const Clock::time_point now :
       {Clock::time_point(std::chrono::seconds(1799107200)),
        Clock::time_point(std::chrono::seconds(4102444800)), Clock::now()}) {
    EXPECT_EQ(BudgetWithinDeadlineMs(0, 150, Clock::time_point::max(), now), 150);
    EXPECT_EQ(BudgetWithinDeadlineMs(60000, 150, Clock::time_point::max(), now), 60000);
  }
  const Clock::time_point now = Clock::now();
  EXPECT_EQ(BudgetWithinDeadlineMs(500, 150, now + std::chrono::milliseconds(100), now), 80);
  EXPECT_EQ(BudgetWithinDeadlineMs(0, 150, now - std::chrono::seconds(1), now), 1);
  EXPECT_EQ(BudgetWithinDeadlineMs(-5, 150, now + std::chrono::seconds(10), now), -5);
}

}  // namespace
}  // namespace losae::planning
