#include "services/fleet/core/fleet_split.h"

#include <cmath>
#include <random>
#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::fleet {
namespace {

using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::UnorderedElementsAre;

// A line of waypoints a0 … a(n-1), 10 m apart.
world::WaypointGraph Line(int n) {
  std::vector<world::GraphNodeSpec> nodes;
  std::vector<world::GraphEdgeSpec> edges;
  for (int i = 0; i < n; ++i) {
    nodes.push_back({"a" + std::to_string(i), 10.0 * i, 0});
    if (i > 0) edges.push_back({"a" + std::to_string(i - 1), "a" + std::to_string(i), std::nullopt});
  }
  return *world::WaypointGraph::Create(nodes, edges);
}

SplitInput LineInput(const world::WaypointGraph& graph) {
  SplitInput input;
  input.graph = &graph;
  for (int i = 0; i < graph.size(); ++i) {
    input.waypoints.push_back(graph.id(i));
    input.probability[graph.id(i)] = 1.0 / graph.size();
    input.objects[graph.id(i)] = 1;
  }
  return input;
}

// Two robots at the two ends of a line, the belief even along it: each searches its own half,
// and the fleet is expected to find the target in about half one robot's time.
TEST(FleetSplitTest, RobotsAtBothEndsTakeTheirOwnHalves) {
  const world::WaypointGraph graph = Line(10);
  SplitInput input = LineInput(graph);
  input.robots = {{"left", "a0", {}}, {"right", "a9", {}}};
  absl::StatusOr<Split> split = SplitSearch(input);
  ASSERT_TRUE(split.ok()) << split.status();
  ASSERT_EQ(split->shares.size(), 2u);
  EXPECT_THAT(split->shares[0].waypoints, ElementsAre("a0", "a1", "a2", "a3", "a4"));
  EXPECT_THAT(split->shares[1].waypoints, ElementsAre("a9", "a8", "a7", "a6", "a5"));
  SplitInput alone = input;
  alone.robots = {{"left", "a0", {}}};
  absl::StatusOr<Split> one = SplitSearch(alone);
  ASSERT_TRUE(one.ok());
  EXPECT_LT(split->expected_seconds, 0.6 * one->expected_seconds);
  EXPECT_DOUBLE_EQ(ExpectedSecondsToFind(input, split->shares), split->expected_seconds);
}

// Where the belief is goes first, whichever robot is nearer to it: the robot beside the likely
// place takes it, the other sweeps the unlikely rest.
TEST(FleetSplitTest, TheLikelyPlaceGoesToTheRobotNearIt) {
  const world::WaypointGraph graph = Line(6);
  SplitInput input = LineInput(graph);
  for (auto& [w, p] : input.probability) p = 0.02;
  input.probability["a4"] = 0.9;
  input.robots = {{"near", "a5", {}}, {"far", "a0", {}}};
  absl::StatusOr<Split> split = SplitSearch(input);
  ASSERT_TRUE(split.ok());
  ASSERT_FALSE(split->shares[0].waypoints.empty());
  EXPECT_EQ(split->shares[0].waypoints.front(), "a4");
  std::set<std::string> all;
  for (const Share& s : split->shares) all.insert(s.waypoints.begin(), s.waypoints.end());
  EXPECT_EQ(all.size(), 6u);  // every place once
}

// Places no memory points at are still searched (the coverage), by whoever is done soonest; a
// share without a remembered place takes one from a robot with two, so that each robot's
// orchestrator has one to plan from.
TEST(FleetSplitTest, EveryShareHoldsARememberedPlaceWhenThereAreEnough) {
  const world::WaypointGraph graph = Line(8);
  SplitInput input;
  input.graph = &graph;
  for (int i = 0; i < 8; ++i) input.waypoints.push_back(graph.id(i));
  // Remembered objects only at a0 and a1: the robot at a7 would get only the empty east end.
  input.objects = {{"a0", 2}, {"a1", 1}};
  input.probability = {{"a0", 0.5}, {"a1", 0.5}};
  input.robots = {{"west", "a0", {}}, {"east", "a7", {}}};
  absl::StatusOr<Split> split = SplitSearch(input);
  ASSERT_TRUE(split.ok());
  for (const Share& share : split->shares) {
    EXPECT_TRUE(std::any_of(share.waypoints.begin(), share.waypoints.end(),
                            [](const std::string& w) { return w == "a0" || w == "a1"; }))
        << share.robot;
  }
  input.remembered_in_every_share = false;
  absl::StatusOr<Split> free = SplitSearch(input);
  ASSERT_TRUE(free.ok());
  EXPECT_THAT(free->shares[0].waypoints, ::testing::IsSupersetOf({"a0", "a1"}));
}

// On seeded grids with a random belief, a second robot never makes the expected time worse, and
// every place is in exactly one share.
TEST(FleetSplitTest, ASecondRobotNeverHurts) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<world::GraphNodeSpec> nodes;
    std::vector<world::GraphEdgeSpec> edges;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 5; ++j) {
        const std::string id = "g" + std::to_string(i) + "_" + std::to_string(j);
        nodes.push_back({id, 8.0 * i, 8.0 * j});
        if (i > 0) edges.push_back({"g" + std::to_string(i - 1) + "_" + std::to_string(j), id, std::nullopt});
        if (j > 0) edges.push_back({"g" + std::to_string(i) + "_" + std::to_string(j - 1), id, std::nullopt});
      }
    }
    const world::WaypointGraph graph = *world::WaypointGraph::Create(nodes, edges);
    SplitInput input;
    input.graph = &graph;
    std::uniform_real_distribution<double> p(0, 1);
    for (int i = 0; i < graph.size(); ++i) {
      input.waypoints.push_back(graph.id(i));
      if (p(rng) < 0.5) {
        input.probability[graph.id(i)] = std::pow(p(rng), 3);
        input.objects[graph.id(i)] = 1 + static_cast<int>(rng() % 3);
      }
    }
    const std::string start = graph.id(static_cast<int>(rng() % graph.size()));
    input.robots = {{"one", start, {}}};
    const absl::StatusOr<Split> alone = SplitSearch(input);
    input.robots = {{"one", start, {}}, {"two", graph.id(static_cast<int>(rng() % graph.size())), {}}};
    const absl::StatusOr<Split> two = SplitSearch(input);
    ASSERT_TRUE(alone.ok() && two.ok());
    EXPECT_LE(two->expected_seconds, alone->expected_seconds + 1e-9) << "trial " << trial;
    std::multiset<std::string> all;
    for (const Share& share : two->shares) all.insert(share.waypoints.begin(), share.waypoints.end());
    EXPECT_EQ(all.size(), input.waypoints.size());
    EXPECT_EQ(std::set<std::string>(all.begin(), all.end()).size(), input.waypoints.size());
  }
}

// Each robot is priced at its own pace: of two robots at the two ends of a line, the one that
// walks and scans at a third of the other's speed gets the smaller share.
TEST(FleetSplitTest, ASlowerRobotTakesLess) {
  const world::WaypointGraph graph = Line(12);
  SplitInput input = LineInput(graph);
  RobotPace slow = DefaultPace(search::TimeModel());
  slow.time.walk_speed_mps /= 3;
  slow.time.scan_seconds_per_stop *= 3;
  slow.time.scan_seconds_per_object *= 3;
  slow.look_around_seconds *= 3;
  input.robots = {{"quick", "a0", {}}, {"slow", "a11", slow}};
  absl::StatusOr<Split> split = SplitSearch(input);
  ASSERT_TRUE(split.ok()) << split.status();
  EXPECT_GE(split->shares[0].waypoints.size(), 8u);
  EXPECT_LE(split->shares[1].waypoints.size(), 4u);
  EXPECT_EQ(split->shares[0].waypoints.size() + split->shares[1].waypoints.size(), 12u);
  // Priced as equals, they halve it.
  input.robots[1].pace = std::nullopt;
  absl::StatusOr<Split> even = SplitSearch(input);
  ASSERT_TRUE(even.ok());
  EXPECT_EQ(even->shares[1].waypoints.size(), 6u);
}

// A place where nothing is remembered takes a look round, not a scan: the robot whose look rounds
// are dear leaves them to the other.
TEST(FleetSplitTest, LookRoundsGoToTheRobotQuickestAtThem) {
  const world::WaypointGraph graph = Line(6);
  SplitInput input = LineInput(graph);
  input.objects = {{"a0", 1}, {"a5", 1}};
  input.probability = {{"a0", 0.5}, {"a5", 0.5}};
  RobotPace dear = DefaultPace(search::TimeModel());
  dear.look_around_seconds *= 20;
  input.robots = {{"quick", "a0", {}}, {"dear", "a5", dear}};
  absl::StatusOr<Split> split = SplitSearch(input);
  ASSERT_TRUE(split.ok()) << split.status();
  EXPECT_THAT(split->shares[1].waypoints, ElementsAre("a5"));
  EXPECT_THAT(split->shares[0].waypoints, UnorderedElementsAre("a0", "a1", "a2", "a3", "a4"));
}

TEST(FleetSplitTest, BadInputIsNamed) {
  const world::WaypointGraph graph = Line(3);
  SplitInput input = LineInput(graph);
  EXPECT_THAT(std::string(SplitSearch(input).status().message()), HasSubstr("no robot"));
  input.robots = {{"r", "nowhere", {}}};
  EXPECT_THAT(std::string(SplitSearch(input).status().message()), HasSubstr("\"nowhere\""));
  input.robots = {{"r", "a0", {}}};
  input.waypoints.push_back("a1");
  EXPECT_THAT(std::string(SplitSearch(input).status().message()), HasSubstr("twice"));
  input.waypoints = {"zz"};
  EXPECT_EQ(SplitSearch(input).status().code(), absl::StatusCode::kInvalidArgument);
  input.waypoints = {"a0"};
  RobotPace still = DefaultPace(search::TimeModel());
  still.time.walk_speed_mps = 0;
  input.robots = {{"r", "a0", still}};
  EXPECT_THAT(std::string(SplitSearch(input).status().message()),
              AllOf(HasSubstr("robot r"), HasSubstr("walk_speed_mps")));
  still = DefaultPace(search::TimeModel());
  still.look_around_seconds = -1;
  input.robots = {{"r", "a0", still}};
  EXPECT_THAT(std::string(SplitSearch(input).status().message()), HasSubstr("look_around_seconds"));
}

// A waypoint no robot can reach is in no share.
TEST(FleetSplitTest, AnUnreachablePlaceIsLeftOut) {
  std::vector<world::GraphNodeSpec> nodes = {{"a", 0, 0}, {"b", 5, 0}, {"island", 50, 0}};
  const world::WaypointGraph graph = *world::WaypointGraph::Create(nodes, {{"a", "b", std::nullopt}});
  SplitInput input;
  input.graph = &graph;
  input.waypoints = {"a", "b", "island"};
  input.robots = {{"r", "a", {}}};
  absl::StatusOr<Split> split = SplitSearch(input);
  ASSERT_TRUE(split.ok());
  EXPECT_THAT(split->shares[0].waypoints, UnorderedElementsAre("a", "b"));
}

}  // namespace
}  // namespace losae::fleet
