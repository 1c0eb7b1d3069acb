#include "services/planning/testing/random_farm.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"

namespace losae::planning::testing {

RandomFarm MakeRandomFarm(std::mt19937_64& rng, int waypoints, int stops) {
  const double side = 10.0 * std::sqrt(static_cast<double>(waypoints));
  std::uniform_real_distribution<double> coord(0, side);
  std::vector<world::GraphNodeSpec> nodes;
  for (int i = 0; i < waypoints; ++i) {
    nodes.push_back({absl::StrCat("w", 10000 + i), coord(rng), coord(rng)});
  }
  const size_t n = static_cast<size_t>(waypoints);
  std::vector<std::vector<double>> d(n, std::vector<double>(n, INFINITY));
  std::vector<world::GraphEdgeSpec> edges;
  std::uniform_real_distribution<double> detour(1.0, 1.4);
  auto straight = [&](size_t a, size_t b) {
    return std::hypot(nodes[a].x - nodes[b].x, nodes[a].y - nodes[b].y);
  };
  auto join = [&](size_t a, size_t b) {
    if (a == b || d[a][b] < INFINITY) return;
    const double length = straight(a, b) * detour(rng);
    edges.push_back({nodes[a].id, nodes[b].id, length});
    d[a][b] = d[b][a] = length;
  };
  for (size_t i = 1; i < n; ++i) {
    size_t nearest = 0;
    for (size_t j = 1; j < i; ++j) {
      if (straight(i, j) < straight(i, nearest)) nearest = j;
    }
    join(i, nearest);  // keeps the graph connected
  }
  std::uniform_int_distribution<size_t> any(0, n - 1);
  for (size_t extra = 0; extra < n / 2; ++extra) {
    // A shortcut between a waypoint and one of its closer neighbours.
    const size_t a = any(rng);
    size_t best = a;
    for (int tries = 0; tries < 4; ++tries) {
      const size_t b = any(rng);
      if (b != a && (best == a || straight(a, b) < straight(a, best))) best = b;
    }
    join(a, best);
  }
  for (size_t i = 0; i < n; ++i) d[i][i] = 0;
  for (size_t k = 0; k < n; ++k)
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < n; ++j) d[i][j] = std::min(d[i][j], d[i][k] + d[k][j]);

  RandomFarm farm{*MakePlanningGraph(nodes, edges, {}, PlannerConfig{}), {}, d, {}};
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  const size_t start = order[0];
  farm.query.start_waypoint_id = nodes[start].id;
  std::exponential_distribution<double> probability(1.0);
  std::uniform_int_distribution<int> count(1, 3);
  std::map<size_t, double> score;
  double total = 0;
  for (int s = 0; s < stops; ++s) {
    const size_t node = order[static_cast<size_t>(1 + s)];
    for (int o = count(rng); o > 0; --o) {
      const double p = probability(rng);
      farm.query.objects.push_back({absl::StrCat("object", o), nodes[node].id, p});
      score[node] += p;
      total += p;
    }
  }
  // Waypoint ids are zero-padded, so node order is id order, as the planner indexes its stops.
  std::vector<size_t> stop_nodes;
  for (const auto& [node, s] : score) stop_nodes.push_back(node);
  Instance& instance = farm.instance;
  instance.n = static_cast<int>(stop_nodes.size());
  for (size_t a : stop_nodes) {
    instance.score.push_back(score[a] / total);
    instance.start_distance.push_back(d[start][a]);
    for (size_t b : stop_nodes) instance.dist.push_back(d[a][b]);
  }
  return farm;
}

}  // namespace losae::planning::testing
