#include "common/search/search_spec.h"

#include <utility>

namespace losae::search {

absl::Status SearchSpec::Validate() const {
  if (absl::Status s = Policy().Validate(); !s.ok()) return s;
  if (absl::Status s = time.Validate(); !s.ok()) return s;
  return looks.Validate();
}

SideViews SearchSpec::EffectiveSideViews() const {
  return looks.side_view_distance_m > 0 ? side_views : SideViews::kNever;
}

SearchConfig SearchSpec::Policy() const {
  SearchConfig config;
  config.stop_mass = stop_mass;
  config.planned_mass = planned_mass;
  config.coverage = coverage;
  config.unremembered_mass = unremembered_mass;
  config.replan = replan;
  config.miss_rate = time.miss_rate;
  config.revisit_searched = revisit_searched;
  config.side_views = EffectiveSideViews();
  config.max_stops_per_stop = max_stops_per_stop;
  return config;
}

SearchCosts SearchSpec::Costs(
    std::function<double(const std::string&, const std::string&)> distance_m,
    std::map<std::string, int> objects_at,
    std::map<std::string, std::vector<StopObject>> stop_objects) const {
  SearchCosts costs;
  costs.time = time;
  costs.distance_m = std::move(distance_m);
  costs.objects_at = std::move(objects_at);
  costs.looks = looks;
  costs.stop_objects = std::move(stop_objects);
  return costs;
}

}  // namespace losae::search
