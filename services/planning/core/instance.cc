#include "services/planning/core/instance.h"

namespace losae::planning {

double EvaluateOrder(const Instance& instance, const RouteObjective& objective,
                     const std::vector<int>& order) {
  double cost = 0;
  double mass = 0;
  int previous = -1;
  for (size_t k = 0; k < order.size(); ++k) {
    const int stop = order[k];
    const double distance =
        previous < 0 ? instance.start_distance[static_cast<size_t>(stop)]
                     : instance.Distance(previous, stop);
    cost += objective.LegCost(distance, instance.score[static_cast<size_t>(stop)],
                              static_cast<int>(k), mass);
    mass += instance.score[static_cast<size_t>(stop)];
    previous = stop;
  }
  return cost;
}

}  // namespace losae::planning
