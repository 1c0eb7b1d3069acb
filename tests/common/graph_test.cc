#include "common/world/graph.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::world {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// The tiny world's square: a-b 4, b-c 3, c-d 4, d-a overridden to 5 (Euclidean 3), tail c-e 4.
WaypointGraph Square() {
  auto graph = WaypointGraph::Create(
      {{"a", 0, 0}, {"b", 4, 0}, {"c", 4, 3}, {"d", 0, 3}, {"e", 8, 3}},
      {{"a", "b", std::nullopt}, {"b", "c", std::nullopt}, {"c", "d", std::nullopt},
       {"d", "a", 5.0}, {"c", "e", std::nullopt}});
  EXPECT_TRUE(graph.ok()) << graph.status();
  return *std::move(graph);
}

double Distance(const WaypointGraph& g, const std::string& from, const std::string& to) {
  return g.From(*g.IndexOf(from)).distance[static_cast<size_t>(*g.IndexOf(to))];
}

TEST(WaypointGraphTest, GeodesicDistancesMatchHandComputedValues) {
  WaypointGraph g = Square();
  EXPECT_DOUBLE_EQ(Distance(g, "a", "b"), 4.0);
  EXPECT_DOUBLE_EQ(Distance(g, "a", "c"), 7.0);   // a-b-c; a-d-c is 9
  EXPECT_DOUBLE_EQ(Distance(g, "a", "d"), 5.0);   // the override, not the Euclidean 3
  EXPECT_DOUBLE_EQ(Distance(g, "b", "d"), 7.0);   // b-c-d; b-a-d is 9
  EXPECT_DOUBLE_EQ(Distance(g, "a", "e"), 11.0);
  EXPECT_DOUBLE_EQ(Distance(g, "e", "a"), 11.0);  // undirected
  EXPECT_DOUBLE_EQ(Distance(g, "c", "c"), 0.0);
}

TEST(WaypointGraphTest, RoutesAreReconstructed) {
  WaypointGraph g = Square();
  ShortestPaths from_a = g.From(*g.IndexOf("a"));
  EXPECT_THAT(g.RouteIds(from_a.RouteTo(*g.IndexOf("e"))), ElementsAre("a", "b", "c", "e"));
  EXPECT_THAT(g.RouteIds(from_a.RouteTo(*g.IndexOf("a"))), ElementsAre("a"));
  ShortestPaths from_d = g.From(*g.IndexOf("d"));
  EXPECT_THAT(g.RouteIds(from_d.RouteTo(*g.IndexOf("b"))), ElementsAre("d", "c", "b"));
}

TEST(WaypointGraphTest, EqualLengthRoutesAreChosenDeterministically) {
  // Two routes of length 2 from s to t; the one through the lower index wins.
  auto g = WaypointGraph::Create({{"s", 0, 0}, {"m1", 1, 1}, {"m2", 1, -1}, {"t", 2, 0}},
                                 {{"s", "m2", 1.0}, {"m2", "t", 1.0}, {"s", "m1", 1.0},
                                  {"m1", "t", 1.0}});
  ASSERT_TRUE(g.ok());
  ShortestPaths paths = g->From(0);
  EXPECT_THAT(g->RouteIds(paths.RouteTo(3)), ElementsAre("s", "m1", "t"));
}

// Found by tests/fuzz/plan_fuzz.cc: two waypoints at the same spot (a zero-length edge, as
// GraphNav gives for waypoints recorded where the robot stood still) tie at every distance. The
// equal-length rule then made each the other's predecessor, and RouteTo looped until memory ran out.
TEST(WaypointGraphTest, ZeroLengthEdgesGiveRoutesWithoutCycles) {
  auto g = WaypointGraph::Create({{"s", 0, 0}, {"b", 2, 0}, {"a", 2, 0}, {"t", 4, 0}},
                                 {{"s", "a", std::nullopt}, {"a", "b", std::nullopt},
                                  {"b", "t", std::nullopt}, {"s", "b", 2.0}});
  ASSERT_TRUE(g.ok()) << g.status();
  for (int source = 0; source < g->size(); ++source) {
    ShortestPaths paths = g->From(source);
    for (int target = 0; target < g->size(); ++target) {
      const std::vector<int> route = paths.RouteTo(target);
      ASSERT_LE(route.size(), static_cast<size_t>(g->size())) << source << " → " << target;
      EXPECT_EQ(route.front(), source);
      EXPECT_EQ(route.back(), target);
    }
  }
  EXPECT_THAT(g->RouteIds(g->From(0).RouteTo(3)), ElementsAre("s", "b", "t"));
}

// The same with lengths so different that adding the short one changes nothing in a double.
TEST(WaypointGraphTest, LengthsBelowRoundingGiveRoutesWithoutCycles) {
  // The start has the highest index, so that the rule prefers a and b to it as predecessors.
  auto g = WaypointGraph::Create({{"a", 1, 0}, {"b", 2, 0}, {"t", 3, 0}, {"s", 0, 0}},
                                 {{"s", "a", 1e20}, {"a", "b", 1.0}, {"s", "b", 1e20},
                                  {"b", "t", 1.0}});
  ASSERT_TRUE(g.ok()) << g.status();
  const std::vector<int> route = g->From(3).RouteTo(2);
  ASSERT_LE(route.size(), 4u);
  EXPECT_EQ(route.front(), 3);
  EXPECT_EQ(route.back(), 2);
}

TEST(WaypointGraphTest, UnreachableNodesHaveInfiniteDistanceAndNoRoute) {
  auto g = WaypointGraph::Create({{"a", 0, 0}, {"b", 1, 0}, {"island", 5, 5}},
                                 {{"a", "b", std::nullopt}});
  ASSERT_TRUE(g.ok());
  ShortestPaths paths = g->From(0);
  EXPECT_FALSE(paths.Reachable(2));
  EXPECT_TRUE(std::isinf(paths.distance[2]));
  EXPECT_TRUE(paths.RouteTo(2).empty());
  GraphStats stats = ComputeGraphStats(*g);
  EXPECT_EQ(stats.connected_components, 2);
  EXPECT_DOUBLE_EQ(stats.diameter, 1.0);
}

TEST(WaypointGraphTest, DiameterIsTheLongestGeodesic) {
  GraphStats stats = ComputeGraphStats(Square());
  EXPECT_DOUBLE_EQ(stats.diameter, 11.0);  // a to e
  EXPECT_EQ(stats.connected_components, 1);
}

TEST(WaypointGraphTest, AllPairsAgreesWithSingleSource) {
  WaypointGraph g = Square();
  std::vector<ShortestPaths> all = g.AllPairs();
  ASSERT_EQ(all.size(), 5u);
  for (int s = 0; s < g.size(); ++s) EXPECT_EQ(all[static_cast<size_t>(s)].distance, g.From(s).distance);
}

TEST(WaypointGraphTest, RejectsBadInputNamingTheEntry) {
  auto dup = WaypointGraph::Create({{"a", 0, 0}, {"a", 1, 0}}, {});
  EXPECT_THAT(dup.status().message(), HasSubstr("waypoints[1]: duplicate waypoint id \"a\""));
  auto unknown = WaypointGraph::Create({{"a", 0, 0}}, {{"a", "zz", std::nullopt}});
  EXPECT_THAT(unknown.status().message(), HasSubstr("edges[0] (a - zz): unknown waypoint \"zz\""));
  auto negative = WaypointGraph::Create({{"a", 0, 0}, {"b", 1, 0}}, {{"a", "b", -1.0}});
  EXPECT_THAT(negative.status().message(), HasSubstr("edges[0] (a - b): negative length"));
  auto nan = WaypointGraph::Create({{"a", 0, 0}, {"b", 1, 0}}, {{"a", "b", std::nan("")}});
  EXPECT_THAT(nan.status().message(), HasSubstr("length must be finite"));
  auto loop = WaypointGraph::Create({{"a", 0, 0}}, {{"a", "a", std::nullopt}});
  EXPECT_THAT(loop.status().message(), HasSubstr("must join two waypoints"));
  auto twice = WaypointGraph::Create({{"a", 0, 0}, {"b", 1, 0}},
                                     {{"a", "b", std::nullopt}, {"b", "a", 2.0}});
  EXPECT_THAT(twice.status().message(), HasSubstr("edges[1] (b - a): duplicate edge"));
  auto inf = WaypointGraph::Create({{"a", INFINITY, 0}}, {});
  EXPECT_THAT(inf.status().message(), HasSubstr("waypoints[0] (\"a\"): coordinates must be finite"));
  auto empty = WaypointGraph::Create({{"", 0, 0}}, {});
  EXPECT_THAT(empty.status().message(), HasSubstr("waypoints[0]: empty id"));
  for (const auto* status : {&dup.status(), &unknown.status(), &negative.status()}) {
    EXPECT_EQ(status->code(), absl::StatusCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace losae::world
