#include "common/search/distance_oracle.h"

#include <optional>

namespace losae::search {

const world::ShortestPaths* DistanceOracle::PathsFrom(const std::string& waypoint) const {
  const std::optional<int> node = graph_->IndexOf(waypoint);
  if (!node.has_value()) return nullptr;
  auto it = paths_from_.find(*node);
  if (it == paths_from_.end()) it = paths_from_.emplace(*node, graph_->From(*node)).first;
  return &it->second;
}

double DistanceOracle::Distance(const std::string& from, const std::string& to) const {
  const world::ShortestPaths* paths = PathsFrom(from);
  const std::optional<int> goal = graph_->IndexOf(to);
  if (paths == nullptr || !goal.has_value() || !paths->Reachable(*goal)) return 0;
  return paths->distance[static_cast<size_t>(*goal)];
}

std::vector<std::string> DistanceOracle::Route(const std::string& from,
                                               const std::string& to) const {
  const world::ShortestPaths* paths = PathsFrom(from);
  const std::optional<int> goal = graph_->IndexOf(to);
  if (paths == nullptr || !goal.has_value()) return {};
  std::vector<int> route = paths->RouteTo(*goal);
  if (!route.empty()) route.erase(route.begin());  // where the robot stands
  return graph_->RouteIds(route);
}

std::function<double(const std::string&, const std::string&)> DistanceOracle::AsFunction() const {
  return [this](const std::string& from, const std::string& to) { return Distance(from, to); };
}

}  // namespace losae::search
