#include "absl/strings/string_view.h"
#include "common/world/graph.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"

namespace losae::world {

std::vector<int> ShortestPaths::RouteTo(int target) const {
  std::vector<int> route;
  if (target < 0 || static_cast<size_t>(target) >= distance.size() || !Reachable(target)) {
    return route;
  }
  for (int node = target; node != -1; node = previous[static_cast<size_t>(node)]) {
    route.push_back(node);
  }
  std::reverse(route.begin(), route.end());
  return route;
}

absl::StatusOr<WaypointGraph> WaypointGraph::Create(std::vector<GraphNodeSpec> nodes,
                                                    const std::vector<GraphEdgeSpec>& edges) {
  WaypointGraph graph;
  graph.index_.reserve(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    const GraphNodeSpec& node = nodes[i];
    if (node.id.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("waypoints[", i, "]: empty id"));
    }
    if (!std::isfinite(node.x) || !std::isfinite(node.y)) {
      return absl::InvalidArgumentError(
          absl::StrCat("waypoints[", i, "] (\"", node.id, "\"): coordinates must be finite"));
    }
    if (!graph.index_.emplace(node.id, static_cast<int>(i)).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("waypoints[", i, "]: duplicate waypoint id \"", node.id, "\""));
    }
  }
  graph.nodes_ = std::move(nodes);
  graph.adjacency_.resize(graph.nodes_.size());

  absl::flat_hash_set<std::pair<int, int>> seen_pairs;
  for (size_t i = 0; i < edges.size(); ++i) {
    const GraphEdgeSpec& edge = edges[i];
    const std::string where = absl::StrCat("edges[", i, "] (", edge.from, " - ", edge.to, ")");
    std::optional<int> a = graph.IndexOf(edge.from);
    std::optional<int> b = graph.IndexOf(edge.to);
    if (!a.has_value() || !b.has_value()) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, ": unknown waypoint \"", a.has_value() ? edge.to : edge.from, "\""));
    }
    if (*a == *b) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": an edge must join two waypoints"));
    }
    double length = 0;
    if (edge.length.has_value()) {
      length = *edge.length;
      if (!std::isfinite(length)) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": length must be finite"));
      }
      if (length < 0) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": negative length ", length));
      }
    } else {
      length = std::hypot(graph.x(*a) - graph.x(*b), graph.y(*a) - graph.y(*b));
      if (!std::isfinite(length)) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": the distance between its waypoints is not finite"));
      }
    }
    if (!seen_pairs.insert({std::min(*a, *b), std::max(*a, *b)}).second) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": duplicate edge (at most one edge per pair of waypoints)"));
    }
    graph.adjacency_[static_cast<size_t>(*a)].push_back({*b, length});
    graph.adjacency_[static_cast<size_t>(*b)].push_back({*a, length});
  }
  for (auto& list : graph.adjacency_) {
    std::sort(list.begin(), list.end(),
              [](const Neighbor& l, const Neighbor& r) { return l.node < r.node; });
  }
  graph.edge_count_ = static_cast<int>(edges.size());
  return graph;
}

std::optional<int> WaypointGraph::IndexOf(absl::string_view id) const {
  auto it = index_.find(id);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

ShortestPaths WaypointGraph::From(int source) const {
  ShortestPaths paths;
  paths.source = source;
  paths.distance.assign(nodes_.size(), kUnreachable);
  paths.previous.assign(nodes_.size(), -1);
  // A settled node's predecessor is final: a tie (a zero-length edge, or a length too small to
  // change a large distance) must not make it the successor of a node settled after it, which
  // would close a cycle of predecessors.
  std::vector<bool> settled(nodes_.size(), false);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  paths.distance[static_cast<size_t>(source)] = 0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    auto [dist, node] = queue.top();
    queue.pop();
    if (settled[static_cast<size_t>(node)]) continue;  // a stale entry: settled at less
    settled[static_cast<size_t>(node)] = true;
    for (const Neighbor& next : adjacency_[static_cast<size_t>(node)]) {
      if (settled[static_cast<size_t>(next.node)]) continue;
      const double candidate = dist + next.length;
      double& best = paths.distance[static_cast<size_t>(next.node)];
      int& prev = paths.previous[static_cast<size_t>(next.node)];
      if (candidate < best || (candidate == best && node < prev)) {
        const bool improved = candidate < best;
        best = candidate;
        prev = node;
        if (improved) queue.push({candidate, next.node});
      }
    }
  }
  return paths;
}

std::vector<ShortestPaths> WaypointGraph::AllPairs() const {
  std::vector<ShortestPaths> all;
  all.reserve(nodes_.size());
  for (int source = 0; source < size(); ++source) all.push_back(From(source));
  return all;
}

std::vector<std::string> WaypointGraph::RouteIds(const std::vector<int>& route) const {
  std::vector<std::string> ids;
  ids.reserve(route.size());
  for (int node : route) ids.push_back(id(node));
  return ids;
}

GraphStats ComputeGraphStats(const WaypointGraph& graph) {
  GraphStats stats;
  std::vector<int> component(static_cast<size_t>(graph.size()), -1);
  for (int source = 0; source < graph.size(); ++source) {
    ShortestPaths paths = graph.From(source);
    for (int node = 0; node < graph.size(); ++node) {
      if (!paths.Reachable(node)) continue;
      stats.diameter = std::max(stats.diameter, paths.distance[static_cast<size_t>(node)]);
      if (component[static_cast<size_t>(source)] == -1) {
        component[static_cast<size_t>(source)] = stats.connected_components++;
      }
      component[static_cast<size_t>(node)] = component[static_cast<size_t>(source)];
    }
  }
  return stats;
}

}  // namespace losae::world
