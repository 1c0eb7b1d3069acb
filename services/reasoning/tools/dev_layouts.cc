#include "services/reasoning/tools/dev_layouts.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace losae::reasoning {

world::World LayOutDevFarm(const DevFarm& farm, uint64_t seed, const DevLayoutOptions& options) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> across(0, options.field_width_m),
      along(0, options.field_depth_m), turn(0, 2 * M_PI);
  world::World w;
  w.name = absl::StrCat(farm.name, " (layout ", seed, ")");
  std::vector<std::pair<double, double>> centres;
  auto far_enough = [&](double x, double y) {
    return std::all_of(centres.begin(), centres.end(), [&](const auto& c) {
      return std::hypot(c.first - x, c.second - y) >= options.min_place_gap_m;
    });
  };
  auto scatter = [&]() {
    // A crowded field takes the last try: the gap is a preference, not a rule.
    double x = across(rng), y = along(rng);
    for (int attempt = 0; attempt < 200 && !far_enough(x, y); ++attempt)
      x = across(rng), y = along(rng);
    centres.push_back({x, y});
    return centres.back();
  };
  const auto [start_x, start_y] = scatter();
  w.waypoints.push_back({"start", start_x, start_y, ""});
  std::vector<std::pair<std::string, std::string>> stop_labels;  // (stop, label)
  for (size_t p = 0; p < farm.places.size(); ++p) {
    const auto [cx, cy] = scatter();
    const std::vector<std::string>& labels = farm.places[p];
    const int per_stop = std::max(1, options.labels_per_stop);
    const int stops = (static_cast<int>(labels.size()) + per_stop - 1) / per_stop;
    const double phase = turn(rng);
    for (int s = 0; s < stops; ++s) {
      const double angle = phase + 2 * M_PI * s / stops;
      const double r = stops == 1 ? 0.0 : options.place_radius_m;
      world::Waypoint stop{absl::StrCat("p", p, "s", s), cx + r * std::cos(angle),
                           cy + r * std::sin(angle), ""};
      for (int i = s * per_stop; i < std::min<int>((s + 1) * per_stop, labels.size()); ++i) {
        w.objects.push_back({labels[static_cast<size_t>(i)], stop.id, stop.x, stop.y, 0.5, {}});
        stop_labels.push_back({stop.id, labels[static_cast<size_t>(i)]});
      }
      w.waypoints.push_back(std::move(stop));
    }
  }
  for (size_t i = 0; i < w.waypoints.size(); ++i) {
    for (size_t j = i + 1; j < w.waypoints.size(); ++j)
      w.edges.push_back({w.waypoints[i].id, w.waypoints[j].id, std::nullopt});
  }
  for (const DevItem& item : farm.items) {
    std::vector<std::string> holding;
    for (const auto& [stop, label] : stop_labels) {
      if (std::find(item.near.begin(), item.near.end(), label) != item.near.end())
        holding.push_back(stop);
    }
    if (holding.empty()) continue;  // LoadDevSet refuses such items; kept safe for a hand-made farm
    const std::string& at = holding[std::uniform_int_distribution<size_t>(0, holding.size() - 1)(rng)];
    const auto stop = std::find_if(w.waypoints.begin(), w.waypoints.end(),
                                   [&](const world::Waypoint& x) { return x.id == at; });
    w.trials.push_back({item.target, at, {stop->x + 0.4, stop->y, 0.5}, "start"});
  }
  return w;
}

}  // namespace losae::reasoning
