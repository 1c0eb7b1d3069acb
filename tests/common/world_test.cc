#include "common/world/world.h"

#include <functional>
#include <set>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace losae::world {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Json = nlohmann::json;

Json ValidWorld() {
  return Json::parse(R"({
    "name": "test-farm",
    "waypoints": [
      {"id": "w01", "x": 0.0, "y": 0.0, "room": "tool storage"},
      {"id": "w02", "x": 3.0, "y": 4.0},
      {"id": "w03", "x": 6.0, "y": 4.0, "room": "water station"}
    ],
    "edges": [{"from": "w01", "to": "w02"}, {"from": "w02", "to": "w03", "length": 4.2}],
    "objects": [
      {"label": "hammer", "waypoint": "w01", "x": 0.5, "y": 0.5, "z": 0.8, "marker_id": 3},
      {"label": "water tap", "waypoint": "w03", "x": 6.5, "y": 4.5, "z": 0.5, "marker_id": 4}
    ],
    "rooms": [{"name": "tool storage", "waypoints": ["w02"]}],
    "trials": [{"target": "drill", "target_waypoint": "w03", "target_xyz": [6.3, 4.1, 0.8],
                "start": "w01"}],
    "comment": "unknown keys are ignored"
  })");
}

absl::Status ParseMutated(const std::function<void(Json&)>& mutate) {
  Json world = ValidWorld();
  mutate(world);
  return ParseWorld(world.dump()).status();
}

void ExpectRejected(const std::function<void(Json&)>& mutate, const std::string& message) {
  absl::Status status = ParseMutated(mutate);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
  EXPECT_THAT(std::string(status.message()), HasSubstr(message));
}

TEST(WorldTest, ParsesAValidWorld) {
  absl::StatusOr<World> world = ParseWorld(ValidWorld().dump());
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->name, "test-farm");
  ASSERT_EQ(world->waypoints.size(), 3u);
  EXPECT_EQ(world->waypoints[0].room, "tool storage");
  ASSERT_EQ(world->edges.size(), 2u);
  EXPECT_FALSE(world->edges[0].length.has_value());
  EXPECT_DOUBLE_EQ(*world->edges[1].length, 4.2);
  ASSERT_EQ(world->objects.size(), 2u);
  EXPECT_EQ(world->objects[1].label, "water tap");
  EXPECT_EQ(*world->objects[0].marker_id, 3);
  ASSERT_EQ(world->trials.size(), 1u);
  EXPECT_EQ(world->trials[0].target, "drill");
  EXPECT_DOUBLE_EQ(world->trials[0].target_xyz[2], 0.8);
  EXPECT_FALSE(world->trials[0].random_start());
}

TEST(WorldTest, RoundTripsThroughJson) {
  absl::StatusOr<World> first = ParseWorld(ValidWorld().dump());
  ASSERT_TRUE(first.ok());
  const std::string text = WorldToJson(*first);
  absl::StatusOr<World> second = ParseWorld(text);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(WorldToJson(*second), text);
  EXPECT_FALSE(second->edges[0].length.has_value());  // a default length stays a default
  EXPECT_EQ(second->objects[0].marker_id, first->objects[0].marker_id);
  EXPECT_EQ(second->rooms[0].waypoints, first->rooms[0].waypoints);
}

TEST(WorldTest, GeodesicsUseDefaultAndOverriddenLengths) {
  absl::StatusOr<World> world = ParseWorld(ValidWorld().dump());
  ASSERT_TRUE(world.ok());
  absl::StatusOr<WaypointGraph> graph = BuildGraph(*world);
  ASSERT_TRUE(graph.ok());
  ShortestPaths from_w01 = graph->From(*graph->IndexOf("w01"));
  EXPECT_DOUBLE_EQ(from_w01.distance[1], 5.0);        // Euclidean 3-4-5
  EXPECT_DOUBLE_EQ(from_w01.distance[2], 5.0 + 4.2);  // override, not the Euclidean 3
}

TEST(WorldTest, RoomsComeFromWaypointsAndTheRoomsList) {
  absl::StatusOr<World> world = ParseWorld(ValidWorld().dump());
  ASSERT_TRUE(world.ok());
  auto rooms = RoomMembership(*world);
  ASSERT_EQ(rooms.size(), 2u);
  EXPECT_THAT(rooms["tool storage"], ElementsAre("w01", "w02"));
  EXPECT_THAT(rooms["water station"], ElementsAre("w03"));
}

TEST(WorldTest, RejectsDuplicateIds) {
  ExpectRejected([](Json& w) { w["waypoints"][2]["id"] = "w01"; },
                 "waypoints[2]: duplicate waypoint id \"w01\"");
  ExpectRejected([](Json& w) { w["rooms"].push_back({{"name", "tool storage"}}); },
                 "rooms[1] (\"tool storage\"): duplicate room name");
  ExpectRejected([](Json& w) { w["edges"].push_back({{"from", "w02"}, {"to", "w01"}}); },
                 "edges[2] (w02 - w01): duplicate edge");
}

TEST(WorldTest, RejectsReferencesToUnknownWaypoints) {
  ExpectRejected([](Json& w) { w["edges"][1]["to"] = "w99"; },
                 "edges[1] (w02 - w99): unknown waypoint \"w99\"");
  ExpectRejected([](Json& w) { w["objects"][0]["waypoint"] = "nowhere"; },
                 "objects[0] (\"hammer\"): unknown waypoint \"nowhere\"");
  ExpectRejected([](Json& w) { w["rooms"][0]["waypoints"].push_back("w42"); },
                 "rooms[0] (\"tool storage\"): unknown waypoint \"w42\"");
  ExpectRejected([](Json& w) { w["trials"][0]["target_waypoint"] = "w77"; },
                 "trials[0] (\"drill\"): unknown target_waypoint \"w77\"");
  ExpectRejected([](Json& w) { w["trials"][0]["start"] = "w66"; },
                 "trials[0] (\"drill\"): unknown start waypoint \"w66\"");
}

TEST(WorldTest, RejectsNonFiniteAndMistypedNumbers) {
  // JSON has no NaN; an overflowing literal is the way a non-finite number reaches the parser.
  absl::StatusOr<World> overflow = ParseWorld(
      R"({"waypoints": [{"id": "w01", "x": 1e999, "y": 0}]})");
  EXPECT_EQ(overflow.status().code(), absl::StatusCode::kInvalidArgument);
  ExpectRejected([](Json& w) { w["waypoints"][1]["x"] = "3.0"; },
                 "waypoints[1].x: expected a number, got string");
  ExpectRejected([](Json& w) { w["objects"][1]["z"] = true; },
                 "objects[1].z: expected a number, got boolean");
  ExpectRejected([](Json& w) { w["trials"][0]["target_xyz"] = {1.0, 2.0}; },
                 "trials[0].target_xyz: expected an array of 3 numbers");
  ExpectRejected([](Json& w) { w["trials"][0]["target_xyz"][1] = "x"; },
                 "trials[0].target_xyz[1]: expected a number");
  World world = *ParseWorld(ValidWorld().dump());
  world.objects[0].x = std::nan("");
  EXPECT_THAT(std::string(ValidateWorld(world).message()),
              HasSubstr("objects[0] (\"hammer\"): coordinates must be finite"));
  world = *ParseWorld(ValidWorld().dump());
  world.trials[0].target_xyz[0] = INFINITY;
  EXPECT_THAT(std::string(ValidateWorld(world).message()),
              HasSubstr("trials[0] (\"drill\"): target_xyz must be finite"));
}

TEST(WorldTest, RejectsNegativeLength) {
  ExpectRejected([](Json& w) { w["edges"][1]["length"] = -2.5; },
                 "edges[1] (w02 - w03): negative length -2.5");
}

TEST(WorldTest, RejectsEmptyLabels) {
  ExpectRejected([](Json& w) { w["objects"][1]["label"] = ""; }, "objects[1] (\"\"): empty label");
  ExpectRejected([](Json& w) { w["trials"][0]["target"] = ""; }, "trials[0] (\"\"): empty target");
  ExpectRejected([](Json& w) { w["objects"][0].erase("label"); },
                 "objects[0]: missing \"label\"");
}

TEST(WorldTest, RejectsATrialTargetThatIsAlsoSeen) {
  ExpectRejected([](Json& w) { w["trials"][0]["target"] = "hammer"; },
                 "trials[0] (\"hammer\"): the target is also a seen object's label");
}

TEST(WorldTest, RejectsUnreachableTrialTargets) {
  auto island = [](Json& w) {
    w["waypoints"].push_back({{"id", "island"}, {"x", 50.0}, {"y", 50.0}});
  };
  ExpectRejected(
      [&](Json& w) {
        island(w);
        w["trials"][0]["target_waypoint"] = "island";
      },
      "trials[0] (\"drill\"): target_waypoint \"island\" is unreachable from start \"w01\"");
  ExpectRejected(
      [&](Json& w) {
        island(w);
        w["trials"][0]["start"] = "random";
      },
      "start is \"random\" but target_waypoint \"w03\" is unreachable from waypoint \"island\"");
  // An unreachable waypoint nobody needs is fine.
  EXPECT_TRUE(ParseMutated(island).ok());
}

TEST(WorldTest, RejectsConflictingMarkersAndRooms) {
  ExpectRejected([](Json& w) { w["objects"][1]["marker_id"] = 3; },
                 "objects[1] (\"water tap\"): marker_id 3 already names \"hammer\"");
  ExpectRejected([](Json& w) { w["objects"][1]["marker_id"] = 250; },
                 "marker_id 250 outside DICT_4X4_250");
  ExpectRejected([](Json& w) { w["rooms"][0]["waypoints"].push_back("w03"); },
                 "waypoint \"w03\" is already in room \"water station\"");
  // Two instances of one label may share its marker.
  EXPECT_TRUE(ParseMutated([](Json& w) {
                w["objects"].push_back({{"label", "hammer"}, {"waypoint", "w02"}, {"x", 3.0},
                                        {"y", 4.0}, {"marker_id", 3}});
              }).ok());
}

TEST(WorldTest, ReportsJsonSyntaxErrorsWithLineAndColumn) {
  absl::StatusOr<World> world = ParseWorld("{\n  \"name\": \"x\",\n  \"waypoints\": [,]\n}");
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(world.status().message()), HasSubstr("line 3 column 17"));
  EXPECT_THAT(std::string(ParseWorld("[1, 2]").status().message()),
              HasSubstr("expected a JSON object"));
  EXPECT_THAT(std::string(ParseWorld(R"({"waypoints": {}})").status().message()),
              HasSubstr("waypoints: expected an array"));
  EXPECT_THAT(std::string(ParseWorld(R"({"waypoints": []})").status().message()),
              HasSubstr("the world has none"));
}

TEST(WorldTest, MissingFileIsNotFound) {
  EXPECT_EQ(LoadWorldFile("/nonexistent/world.json").status().code(),
            absl::StatusCode::kNotFound);
}

class ShippedWorldTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedWorldTest, LoadsAndMeetsTheBrief) {
  const std::string path = std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/" +
                           GetParam();
  absl::StatusOr<World> world = LoadWorldFile(path);
  ASSERT_TRUE(world.ok()) << world.status();
  absl::StatusOr<WorldSummary> summary = SummarizeWorld(*world);
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary->connected_components, 1);
  EXPECT_GT(summary->geodesic_diameter, 0);
  EXPECT_FALSE(world->trials.empty());
}

INSTANTIATE_TEST_SUITE_P(Worlds, ShippedWorldTest,
                         ::testing::Values("campus_farm.json", "valley_market_garden.json",
                                           "tiny.json"));

TEST(ShippedWorldTest, CampusFarmMatchesThePaper) {
  const std::string path =
      std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json";
  absl::StatusOr<World> world = LoadWorldFile(path);
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_GE(world->waypoints.size(), 20u);
  EXPECT_LE(world->waypoints.size(), 40u);
  EXPECT_EQ(world->trials.size(), 15u);
  std::set<std::string> labels;
  for (const Object& o : world->objects) labels.insert(o.label);
  for (const char* named : {"farm cart", "drill", "pliers", "watering can", "hammer",
                            "water hose nozzle", "bolt cutters", "water tap", "water pipe",
                            "hand rake", "screwdriver", "shovel", "chisel"}) {
    EXPECT_EQ(labels.count(named), 1u) << named;
  }
  auto rooms = RoomMembership(*world);
  for (const char* area : {"tool storage", "water station", "wash station", "harvest station"}) {
    EXPECT_EQ(rooms.count(area), 1u) << area;
  }
  // About 900 m²: the bounding box of the waypoints.
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const Waypoint& w : world->waypoints) {
    min_x = std::min(min_x, w.x);
    max_x = std::max(max_x, w.x);
    min_y = std::min(min_y, w.y);
    max_y = std::max(max_y, w.y);
  }
  const double area = (max_x - min_x) * (max_y - min_y);
  EXPECT_GT(area, 600);
  EXPECT_LT(area, 1200);
}

TEST(ShippedWorldTest, SecondFarmIsLargerAndDifferent) {
  const std::string path =
      std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/valley_market_garden.json";
  absl::StatusOr<World> world = LoadWorldFile(path);
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_GE(world->waypoints.size(), 40u);
}

}  // namespace
}  // namespace losae::world
