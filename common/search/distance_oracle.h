// Geodesic distances and routes on a waypoint graph, each source's shortest paths computed once:
// the one distance the episode's walk, its costs, its ETA and the offline walk all read.
#ifndef LOSAE_COMMON_SEARCH_DISTANCE_ORACLE_H_
#define LOSAE_COMMON_SEARCH_DISTANCE_ORACLE_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/world/graph.h"

namespace losae::search {

class DistanceOracle {
 public:
  // `graph` is not owned and must outlive the oracle.
  explicit DistanceOracle(const world::WaypointGraph* graph) : graph_(graph) {}

  // The shortest walk from `from` to `to`; 0 when either is unknown or no path joins them (the
  // search plans only stops it can reach).
  double Distance(const std::string& from, const std::string& to) const;
  // The waypoints walked through after `from`, up to and including `to`; empty when unknown.
  std::vector<std::string> Route(const std::string& from, const std::string& to) const;
  // Distance as a function, for SearchCosts.
  std::function<double(const std::string&, const std::string&)> AsFunction() const;

 private:
  const world::ShortestPaths* PathsFrom(const std::string& waypoint) const;

  const world::WaypointGraph* graph_;
  mutable std::map<int, world::ShortestPaths> paths_from_;
};

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_DISTANCE_ORACLE_H_
