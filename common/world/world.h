// The farm world file (DESIGN §4): parse, validate, serialise, and derive the graph and rooms.
#ifndef LOSAE_COMMON_WORLD_WORLD_H_
#define LOSAE_COMMON_WORLD_WORLD_H_

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/world/graph.h"

namespace losae::world {

inline constexpr absl::string_view kRandomStart = "random";
// ArUco DICT_4X4_250 holds ids 0..249.
inline constexpr int kMaxMarkerId = 249;

struct Waypoint {
  std::string id;
  double x = 0;
  double y = 0;
  std::string room;
};

struct Edge {
  std::string from;
  std::string to;
  std::optional<double> length;
};

struct Object {
  std::string label;
  std::string waypoint;
  double x = 0;
  double y = 0;
  double z = 0;
  std::optional<int> marker_id;
};

struct Room {
  std::string name;
  std::vector<std::string> waypoints;
};

struct Trial {
  std::string target;
  std::string target_waypoint;
  std::array<double, 3> target_xyz = {0, 0, 0};
  // A waypoint id or kRandomStart.
  std::string start;
  bool random_start() const { return start == kRandomStart; }
};

struct World {
  std::string name;
  std::vector<Waypoint> waypoints;
  std::vector<Edge> edges;
  std::vector<Object> objects;
  std::vector<Room> rooms;
  std::vector<Trial> trials;
  // Optional: pairs of labels a detector may take for each other (the simulator's camera then
  // shows one's marker for the other now and then: --lookalike_rate).
  std::vector<std::pair<std::string, std::string>> lookalikes;
};

// Parses and validates; every error names the offending entry. Unknown keys are ignored.
absl::StatusOr<World> ParseWorld(absl::string_view json_text);
absl::StatusOr<World> LoadWorldFile(const std::string& path);
// Semantic checks (ParseWorld runs them): ids, references, finiteness, labels, markers, rooms,
// trial reachability. A trial with start "random" needs its target reachable from every waypoint.
absl::Status ValidateWorld(const World& world);

std::string WorldToJson(const World& world, bool pretty = true);

absl::StatusOr<WaypointGraph> BuildGraph(const World& world);

// Room name → its waypoint ids, from both the waypoints' `room` fields and `rooms`; sorted by name,
// waypoints in world order.
std::map<std::string, std::vector<std::string>> RoomMembership(const World& world);

// The distinct labels of the objects at each waypoint that holds two or more kinds, in waypoint
// order, labels sorted: the places a robot that explored this world remembers (what reasoning's
// `places` are).
std::vector<std::vector<std::string>> LabelsByWaypoint(const World& world);

// Marker id → label for everything the simulator paints: the objects' own markers, and for each
// distinct trial target (which has none in the file) the highest id no object uses, counting down
// from kMaxMarkerId in trial order. The perception label map and the harness agree through this.
std::map<int, std::string> MarkerLabels(const World& world);

struct WorldSummary {
  std::string name;
  int waypoints = 0;
  int edges = 0;
  int objects = 0;
  int waypoints_with_objects = 0;
  int distinct_labels = 0;
  int rooms = 0;
  int trials = 0;
  double geodesic_diameter = 0;
  int connected_components = 0;
};
absl::StatusOr<WorldSummary> SummarizeWorld(const World& world);

}  // namespace losae::world

#endif  // LOSAE_COMMON_WORLD_WORLD_H_
