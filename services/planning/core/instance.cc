#include "services/planning/core/instance.h"

namespace losae::planning {

Instance TimedInstance(const Instance& distances, const std::vector<double>& scan_seconds,
                       double speed_mps) {
  Instance timed = distances;
  const size_t n = static_cast<size_t>(distances.n);
  for (size_t j = 0; j < n; ++j) {
    timed.start_distance[j] = distances.start_distance[j] / speed_mps + scan_seconds[j];
    for (size_t i = 0; i < n; ++i) {
      timed.dist[i * n + j] = distances.dist[i * n + j] / speed_mps + scan_seconds[j];
    }
  }
  return timed;
}

double EvaluateOrder(const Instance& instance, const RouteObjective& objective,
                     const std::vector<int>& order) {
  double cost = 0;
  double mass = 0;
  int previous = -1;
  for (size_t k = 0; k < order.size(); ++k) {
    const int stop = order[k];
    const double distance = previous < 0 ? instance.start_distance[static_cast<size_t>(stop)]
                                         : instance.Distance(previous, stop);
    cost += objective.LegCost(distance, instance.score[static_cast<size_t>(stop)],
                              static_cast<int>(k), mass);
    mass += instance.score[static_cast<size_t>(stop)];
    previous = stop;
  }
  return cost;
}

}  // namespace losae::planning
