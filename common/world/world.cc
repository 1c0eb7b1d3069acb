#include "common/world/world.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "nlohmann/json.hpp"

namespace losae::world {
namespace {

using Json = nlohmann::json;

std::string TypeName(const Json& value) { return value.type_name(); }

// Reads typed members of one JSON object, recording the first error with the entry's path.
class Reader {
 public:
  Reader(const Json& object, std::string path) : object_(object), path_(std::move(path)) {}

  const std::string& path() const { return path_; }

  std::string String(const char* key, bool required) {
    const Json* value = Member(key, required);
    if (value == nullptr) return "";
    if (!value->is_string()) {
      Fail(absl::StrCat(path_, ".", key, ": expected a string, got ", TypeName(*value)));
      return "";
    }
    return value->get<std::string>();
  }

  double Number(const char* key, bool required, double fallback = 0) {
    const Json* value = Member(key, required);
    if (value == nullptr) return fallback;
    return AsNumber(*value, absl::StrCat(path_, ".", key));
  }

  std::optional<double> OptionalNumber(const char* key) {
    const Json* value = Member(key, false);
    if (value == nullptr) return std::nullopt;
    return AsNumber(*value, absl::StrCat(path_, ".", key));
  }

  std::optional<int> OptionalInt(const char* key) {
    const Json* value = Member(key, false);
    if (value == nullptr) return std::nullopt;
    if (!value->is_number_integer()) {
      Fail(absl::StrCat(path_, ".", key, ": expected an integer, got ", TypeName(*value)));
      return std::nullopt;
    }
    const long long v = value->get<long long>();
    if (v < -2147483647LL || v > 2147483647LL) {
      Fail(absl::StrCat(path_, ".", key, ": integer out of range"));
      return std::nullopt;
    }
    return static_cast<int>(v);
  }

  const Json* Array(const char* key) {
    const Json* value = Member(key, false);
    if (value == nullptr) return nullptr;
    if (!value->is_array()) {
      Fail(absl::StrCat(path_, ".", key, ": expected an array, got ", TypeName(*value)));
      return nullptr;
    }
    return value;
  }

  double AsNumber(const Json& value, const std::string& where) {
    if (!value.is_number()) {
      Fail(absl::StrCat(where, ": expected a number, got ", TypeName(value)));
      return 0;
    }
    const double v = value.get<double>();
    if (!std::isfinite(v)) Fail(absl::StrCat(where, ": number must be finite"));
    return v;
  }

  void Fail(std::string message) {
    if (status_.ok()) status_ = absl::InvalidArgumentError(std::move(message));
  }
  const absl::Status& status() const { return status_; }

 private:
  const Json* Member(const char* key, bool required) {
    auto it = object_.find(key);
    if (it == object_.end() || it->is_null()) {
      if (required) Fail(absl::StrCat(path_, ": missing \"", key, "\""));
      return nullptr;
    }
    return &*it;
  }

  const Json& object_;
  std::string path_;
  absl::Status status_;
};

// Calls parse(element, path) for each element of root[key], which must be an array of objects.
template <typename Parse>
absl::Status ForEachObject(const Json& root, const char* key, Parse parse) {
  auto it = root.find(key);
  if (it == root.end() || it->is_null()) return absl::OkStatus();
  if (!it->is_array()) {
    return absl::InvalidArgumentError(
        absl::StrCat(key, ": expected an array, got ", TypeName(*it)));
  }
  for (size_t i = 0; i < it->size(); ++i) {
    const std::string path = absl::StrCat(key, "[", i, "]");
    const Json& element = (*it)[i];
    if (!element.is_object()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": expected an object, got ", TypeName(element)));
    }
    Reader reader(element, path);
    parse(reader, element);
    if (!reader.status().ok()) return reader.status();
  }
  return absl::OkStatus();
}

absl::StatusOr<World> FromJson(const Json& root) {
  if (!root.is_object()) {
    return absl::InvalidArgumentError(
        absl::StrCat("world: expected a JSON object, got ", TypeName(root)));
  }
  World world;
  Reader top(root, "world");
  world.name = top.String("name", false);
  if (!top.status().ok()) return top.status();

  absl::Status status = ForEachObject(root, "waypoints", [&](Reader& r, const Json&) {
    Waypoint w;
    w.id = r.String("id", true);
    w.x = r.Number("x", true);
    w.y = r.Number("y", true);
    w.room = r.String("room", false);
    world.waypoints.push_back(std::move(w));
  });
  if (!status.ok()) return status;

  status = ForEachObject(root, "edges", [&](Reader& r, const Json&) {
    Edge e;
    e.from = r.String("from", true);
    e.to = r.String("to", true);
    e.length = r.OptionalNumber("length");
    world.edges.push_back(std::move(e));
  });
  if (!status.ok()) return status;

  status = ForEachObject(root, "objects", [&](Reader& r, const Json&) {
    Object o;
    o.label = r.String("label", true);
    o.waypoint = r.String("waypoint", true);
    o.x = r.Number("x", true);
    o.y = r.Number("y", true);
    o.z = r.Number("z", false, 0.0);
    o.marker_id = r.OptionalInt("marker_id");
    world.objects.push_back(std::move(o));
  });
  if (!status.ok()) return status;

  status = ForEachObject(root, "rooms", [&](Reader& r, const Json& element) {
    Room room;
    room.name = r.String("name", true);
    if (const Json* list = r.Array("waypoints")) {
      for (size_t i = 0; i < list->size(); ++i) {
        if (!(*list)[i].is_string()) {
          r.Fail(absl::StrCat(r.path(), ".waypoints[", i, "]: expected a string"));
          return;
        }
        room.waypoints.push_back((*list)[i].get<std::string>());
      }
    }
    world.rooms.push_back(std::move(room));
  });
  if (!status.ok()) return status;

  status = ForEachObject(root, "trials", [&](Reader& r, const Json& element) {
    Trial t;
    t.target = r.String("target", true);
    t.target_waypoint = r.String("target_waypoint", true);
    t.start = r.String("start", true);
    auto xyz = element.find("target_xyz");
    if (xyz == element.end() || !xyz->is_array() || xyz->size() != 3) {
      r.Fail(absl::StrCat(r.path(), ".target_xyz: expected an array of 3 numbers"));
      return;
    }
    for (size_t k = 0; k < 3; ++k) {
      t.target_xyz[k] = r.AsNumber((*xyz)[k], absl::StrCat(r.path(), ".target_xyz[", k, "]"));
    }
    world.trials.push_back(std::move(t));
  });
  if (!status.ok()) return status;
  if (auto pairs = root.find("lookalikes"); pairs != root.end()) {
    if (!pairs->is_array()) return absl::InvalidArgumentError("lookalikes: expected an array");
    for (size_t i = 0; i < pairs->size(); ++i) {
      const Json& pair = (*pairs)[i];
      if (!pair.is_array() || pair.size() != 2 || !pair[0].is_string() || !pair[1].is_string()) {
        return absl::InvalidArgumentError(
            absl::StrCat("lookalikes[", i, "]: expected two labels, [\"a\", \"b\"]"));
      }
      world.lookalikes.emplace_back(pair[0].get<std::string>(), pair[1].get<std::string>());
    }
  }
  return world;
}

std::string Quoted(const std::string& text) { return absl::StrCat("\"", text, "\""); }

}  // namespace

absl::StatusOr<WaypointGraph> BuildGraph(const World& world) {
  std::vector<GraphNodeSpec> nodes;
  nodes.reserve(world.waypoints.size());
  for (const Waypoint& w : world.waypoints) nodes.push_back({w.id, w.x, w.y});
  std::vector<GraphEdgeSpec> edges;
  edges.reserve(world.edges.size());
  for (const Edge& e : world.edges) edges.push_back({e.from, e.to, e.length});
  return WaypointGraph::Create(std::move(nodes), edges);
}

absl::Status ValidateWorld(const World& world) {
  if (world.waypoints.empty()) return absl::InvalidArgumentError("waypoints: the world has none");
  absl::StatusOr<WaypointGraph> graph = BuildGraph(world);
  if (!graph.ok()) return graph.status();

  std::set<std::string> seen_labels;
  std::map<int, std::string> marker_labels;
  for (size_t i = 0; i < world.objects.size(); ++i) {
    const Object& o = world.objects[i];
    const std::string where = absl::StrCat("objects[", i, "] (", Quoted(o.label), ")");
    if (o.label.empty()) return absl::InvalidArgumentError(absl::StrCat(where, ": empty label"));
    if (!graph->IndexOf(o.waypoint).has_value()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": unknown waypoint ", Quoted(o.waypoint)));
    }
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.z)) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": coordinates must be finite"));
    }
    if (o.marker_id.has_value()) {
      if (*o.marker_id < 0 || *o.marker_id > kMaxMarkerId) {
        return absl::InvalidArgumentError(absl::StrCat(
            where, ": marker_id ", *o.marker_id, " outside DICT_4X4_250 (0..", kMaxMarkerId, ")"));
      }
      auto [it, inserted] = marker_labels.emplace(*o.marker_id, o.label);
      if (!inserted && it->second != o.label) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": marker_id ", *o.marker_id,
                                                       " already names ", Quoted(it->second)));
      }
    }
    seen_labels.insert(o.label);
  }

  std::map<std::string, std::string> waypoint_room;
  for (const Waypoint& w : world.waypoints) {
    if (!w.room.empty()) waypoint_room[w.id] = w.room;
  }
  std::set<std::string> room_names;
  for (size_t i = 0; i < world.rooms.size(); ++i) {
    const Room& room = world.rooms[i];
    const std::string where = absl::StrCat("rooms[", i, "] (", Quoted(room.name), ")");
    if (room.name.empty()) return absl::InvalidArgumentError(absl::StrCat(where, ": empty name"));
    if (!room_names.insert(room.name).second) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": duplicate room name"));
    }
    for (const std::string& id : room.waypoints) {
      if (!graph->IndexOf(id).has_value()) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": unknown waypoint ", Quoted(id)));
      }
      auto [it, inserted] = waypoint_room.emplace(id, room.name);
      if (!inserted && it->second != room.name) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": waypoint ", Quoted(id),
                                                       " is already in room ", Quoted(it->second)));
      }
    }
  }

  for (size_t i = 0; i < world.trials.size(); ++i) {
    const Trial& t = world.trials[i];
    const std::string where = absl::StrCat("trials[", i, "] (", Quoted(t.target), ")");
    if (t.target.empty()) return absl::InvalidArgumentError(absl::StrCat(where, ": empty target"));
    if (seen_labels.count(t.target) > 0) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, ": the target is also a seen object's label; a trial's target must be unseen"));
    }
    std::optional<int> target = graph->IndexOf(t.target_waypoint);
    if (!target.has_value()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": unknown target_waypoint ", Quoted(t.target_waypoint)));
    }
    for (double v : t.target_xyz) {
      if (!std::isfinite(v)) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": target_xyz must be finite"));
      }
    }
    // Undirected graph: reachable from the start iff the start is reachable from the target.
    ShortestPaths from_target = graph->From(*target);
    if (t.random_start()) {
      for (int node = 0; node < graph->size(); ++node) {
        if (!from_target.Reachable(node)) {
          return absl::InvalidArgumentError(absl::StrCat(
              where, ": start is \"random\" but target_waypoint ", Quoted(t.target_waypoint),
              " is unreachable from waypoint ", Quoted(graph->id(node))));
        }
      }
      continue;
    }
    std::optional<int> start = graph->IndexOf(t.start);
    if (!start.has_value()) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, ": unknown start waypoint ", Quoted(t.start), " (a waypoint id or \"random\")"));
    }
    if (!from_target.Reachable(*start)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": target_waypoint ", Quoted(t.target_waypoint),
                       " is unreachable from start ", Quoted(t.start)));
    }
  }
  // A look-alike pair names two different labels the farm has (objects or trial targets).
  std::set<std::string> labels = seen_labels;
  for (const Trial& t : world.trials) labels.insert(t.target);
  for (size_t i = 0; i < world.lookalikes.size(); ++i) {
    const auto& [a, b] = world.lookalikes[i];
    const std::string where = absl::StrCat("lookalikes[", i, "]");
    if (a == b) return absl::InvalidArgumentError(absl::StrCat(where, ": two different labels"));
    for (const std::string& label : {a, b}) {
      if (labels.count(label) == 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            where, ": ", Quoted(label), " is neither an object's label nor a trial target"));
      }
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<World> ParseWorld(absl::string_view json_text) {
  Json root;
  try {
    root = Json::parse(json_text.begin(), json_text.end());
  } catch (const Json::parse_error& e) {
    // Report line and column: the byte offset alone is useless in a hand-edited file.
    const size_t offset = std::min(e.byte, json_text.size());
    size_t line = 1;
    size_t column = 1;
    for (size_t i = 0; i + 1 < offset; ++i) {
      if (json_text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    return absl::InvalidArgumentError(
        absl::StrCat("world: invalid JSON at line ", line, " column ", column, ": ", e.what()));
  } catch (const Json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("world: invalid JSON: ", e.what()));
  }
  absl::StatusOr<World> world = FromJson(root);
  if (!world.ok()) return world.status();
  absl::Status status = ValidateWorld(*world);
  if (!status.ok()) return status;
  return world;
}

absl::StatusOr<World> LoadWorldFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open world file ", path));
  std::stringstream buffer;
  buffer << in.rdbuf();
  absl::StatusOr<World> world = ParseWorld(buffer.str());
  if (!world.ok()) {
    return absl::Status(world.status().code(), absl::StrCat(path, ": ", world.status().message()));
  }
  return world;
}

std::string WorldToJson(const World& world, bool pretty) {
  Json root = Json::object();
  root["name"] = world.name;
  Json waypoints = Json::array();
  for (const Waypoint& w : world.waypoints) {
    Json j = {{"id", w.id}, {"x", w.x}, {"y", w.y}};
    if (!w.room.empty()) j["room"] = w.room;
    waypoints.push_back(std::move(j));
  }
  root["waypoints"] = std::move(waypoints);
  Json edges = Json::array();
  for (const Edge& e : world.edges) {
    Json j = {{"from", e.from}, {"to", e.to}};
    if (e.length.has_value()) j["length"] = *e.length;
    edges.push_back(std::move(j));
  }
  root["edges"] = std::move(edges);
  Json objects = Json::array();
  for (const Object& o : world.objects) {
    Json j = {{"label", o.label}, {"waypoint", o.waypoint}, {"x", o.x}, {"y", o.y}, {"z", o.z}};
    if (o.marker_id.has_value()) j["marker_id"] = *o.marker_id;
    objects.push_back(std::move(j));
  }
  root["objects"] = std::move(objects);
  Json rooms = Json::array();
  for (const Room& r : world.rooms) rooms.push_back({{"name", r.name}, {"waypoints", r.waypoints}});
  root["rooms"] = std::move(rooms);
  Json trials = Json::array();
  for (const Trial& t : world.trials) {
    trials.push_back({{"target", t.target},
                      {"target_waypoint", t.target_waypoint},
                      {"target_xyz", t.target_xyz},
                      {"start", t.start}});
  }
  root["trials"] = std::move(trials);
  if (!world.lookalikes.empty()) {
    Json pairs = Json::array();
    for (const auto& [a, b] : world.lookalikes) pairs.push_back({a, b});
    root["lookalikes"] = std::move(pairs);
  }
  return root.dump(pretty ? 2 : -1, ' ', false, Json::error_handler_t::replace);
}

std::vector<std::vector<std::string>> LabelsByWaypoint(const World& world) {
  std::map<std::string, std::set<std::string>> labels_at;
  for (const Object& o : world.objects) labels_at[o.waypoint].insert(o.label);
  std::vector<std::vector<std::string>> places;
  for (const Waypoint& w : world.waypoints) {
    auto it = labels_at.find(w.id);
    if (it != labels_at.end() && it->second.size() > 1) {
      places.emplace_back(it->second.begin(), it->second.end());
    }
  }
  return places;
}

std::map<std::string, std::vector<std::string>> RoomMembership(const World& world) {
  std::map<std::string, std::string> waypoint_room;
  for (const Waypoint& w : world.waypoints) {
    if (!w.room.empty()) waypoint_room[w.id] = w.room;
  }
  for (const Room& room : world.rooms) {
    for (const std::string& id : room.waypoints) waypoint_room.emplace(id, room.name);
  }
  std::map<std::string, std::vector<std::string>> rooms;
  for (const Room& room : world.rooms) rooms[room.name];  // rooms without waypoints still count
  for (const Waypoint& w : world.waypoints) {
    auto it = waypoint_room.find(w.id);
    if (it != waypoint_room.end()) rooms[it->second].push_back(w.id);
  }
  return rooms;
}

absl::StatusOr<WorldSummary> SummarizeWorld(const World& world) {
  absl::StatusOr<WaypointGraph> graph = BuildGraph(world);
  if (!graph.ok()) return graph.status();
  WorldSummary summary;
  summary.name = world.name;
  summary.waypoints = static_cast<int>(world.waypoints.size());
  summary.edges = static_cast<int>(world.edges.size());
  summary.objects = static_cast<int>(world.objects.size());
  std::set<std::string> object_waypoints;
  std::set<std::string> labels;
  for (const Object& o : world.objects) {
    object_waypoints.insert(o.waypoint);
    labels.insert(o.label);
  }
  summary.waypoints_with_objects = static_cast<int>(object_waypoints.size());
  summary.distinct_labels = static_cast<int>(labels.size());
  summary.rooms = static_cast<int>(RoomMembership(world).size());
  summary.trials = static_cast<int>(world.trials.size());
  GraphStats stats = ComputeGraphStats(*graph);
  summary.geodesic_diameter = stats.diameter;
  summary.connected_components = stats.connected_components;
  return summary;
}

std::map<int, std::string> MarkerLabels(const World& world) {
  std::map<int, std::string> labels;
  for (const Object& o : world.objects) {
    if (o.marker_id.has_value()) labels.emplace(*o.marker_id, o.label);
  }
  std::set<std::string> targets;
  int next = kMaxMarkerId;
  for (const Trial& t : world.trials) {
    if (!targets.insert(t.target).second) continue;
    while (next >= 0 && labels.count(next) > 0) --next;
    if (next < 0) break;
    labels.emplace(next, t.target);
  }
  return labels;
}

}  // namespace losae::world
