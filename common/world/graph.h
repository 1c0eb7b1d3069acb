// The waypoint graph: undirected, weighted edges; geodesic distances by Dijkstra, with routes.
#ifndef LOSAE_COMMON_WORLD_GRAPH_H_
#define LOSAE_COMMON_WORLD_GRAPH_H_

#include <limits>
#include <optional>
#include <string>
#include "absl/strings/string_view.h"
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"

namespace losae::world {

inline constexpr double kUnreachable = std::numeric_limits<double>::infinity();

struct GraphNodeSpec {
  std::string id;
  double x = 0;
  double y = 0;
};

struct GraphEdgeSpec {
  std::string from;
  std::string to;
  // Absent: the Euclidean distance between the two waypoints.
  std::optional<double> length;
};

struct Neighbor {
  int node;
  double length;
};

// Distances and predecessors from one source; kUnreachable where no path exists.
struct ShortestPaths {
  int source = -1;
  std::vector<double> distance;
  std::vector<int> previous;  // -1 at the source and at unreachable nodes

  bool Reachable(int node) const { return distance[static_cast<size_t>(node)] < kUnreachable; }
  // Node indices from the source to `target`, both included; empty when unreachable.
  std::vector<int> RouteTo(int target) const;
};

class WaypointGraph {
 public:
  // Validates: non-empty unique ids, finite coordinates, edges between known distinct waypoints, at
  // most one edge per pair, finite non-negative lengths. Errors name the entry
  // ("waypoints[3] ...", "edges[7] (w01 - w99) ...").
  static absl::StatusOr<WaypointGraph> Create(std::vector<GraphNodeSpec> nodes,
                                              const std::vector<GraphEdgeSpec>& edges);

  int size() const { return static_cast<int>(nodes_.size()); }
  int edge_count() const { return edge_count_; }
  std::optional<int> IndexOf(absl::string_view id) const;
  const std::string& id(int node) const { return nodes_[static_cast<size_t>(node)].id; }
  double x(int node) const { return nodes_[static_cast<size_t>(node)].x; }
  double y(int node) const { return nodes_[static_cast<size_t>(node)].y; }
  const std::vector<Neighbor>& neighbors(int node) const {
    return adjacency_[static_cast<size_t>(node)];
  }

  // Single-source Dijkstra. Ties between equal-length routes go to the lower node index, so routes
  // are deterministic.
  ShortestPaths From(int source) const;
  // One ShortestPaths per node (n Dijkstra runs): for maps of up to a few thousand waypoints.
  std::vector<ShortestPaths> AllPairs() const;

  std::vector<std::string> RouteIds(const std::vector<int>& route) const;

 private:
  WaypointGraph() = default;

  std::vector<GraphNodeSpec> nodes_;
  std::vector<std::vector<Neighbor>> adjacency_;
  absl::flat_hash_map<std::string, int> index_;
  int edge_count_ = 0;
};

struct GraphStats {
  // The longest finite geodesic distance between two waypoints.
  double diameter = 0;
  int connected_components = 0;
};
GraphStats ComputeGraphStats(const WaypointGraph& graph);

}  // namespace losae::world

#endif  // LOSAE_COMMON_WORLD_GRAPH_H_
