// What a search is, in one typed vocabulary: the policy's rules (give-up mass, re-planning, the
// detector's misses, side views, the stop bound), the one time model that plans it, prices its
// scans and estimates its time left, and the geometry of its looks. The orchestrator's flags and
// requests and the offline evaluator's options are each converted into a SearchSpec once; the
// policy's config and costs, the planner's time model and the look plan all come from it.
#ifndef LOSAE_COMMON_SEARCH_SEARCH_SPEC_H_
#define LOSAE_COMMON_SEARCH_SEARCH_SPEC_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "common/search/look_plan.h"
#include "common/search/search_policy.h"
#include "common/search/time_left.h"

namespace losae::search {

struct SearchSpec {
  // Give up once the stops searched hold this much of the belief: below 1, a budget (an
  // evaluation's ablation, a request's explicit stop_mass). 1, the product's default: the search
  // ends NOT_FOUND only once `coverage` is complete (SearchConfig).
  double stop_mass = 1.0;
  // Under full coverage: the plan is followed until its stops hold this much; the rest is visited
  // by expected gain per second (SearchConfig::planned_mass). 0.95 is the give-up mass the
  // planned search was measured with before coverage (the first pass's stops are unchanged).
  double planned_mass = 0.95;
  Coverage coverage = Coverage::kEveryWaypoint;
  // SearchConfig::unremembered_mass.
  double unremembered_mass = 0.1;
  // Re-plan from where the robot stands after every stop searched in vain.
  bool replan = false;
  // Whether a re-plan may send the robot back to a stop it searched: the method's trait
  // (planning::WeighsStopsByProbability).
  bool revisit_searched = false;
  // When the side views are taken (search::SideViews). when_worth_it is the default by
  // measurement (sim, 10 farms, 344 episodes): on farms whose targets hide behind remembered
  // objects it raised the first-pass detection rate from 0.88 to 1.00 (yards) and 0.88 to 0.91
  // (strip) and cut the distance walked by 24 % and 9 %; where nothing hides it cost at most
  // 2.5 m an episode.
  SideViews side_views = SideViews::kWhenWorthIt;
  // Episodes end after this many stops per stop of the first plan (plus one).
  int max_stops_per_stop = 4;
  // The one time model: the planner's (expected_time), the scan's price and the ETA. Its
  // miss_rate is the detector's: an empty stop keeps that share of its belief.
  TimeModel time;
  LookGeometry looks;

  absl::Status Validate() const;
  // The side views this spec takes (none without a side-view distance).
  SideViews EffectiveSideViews() const;
  // The policy's rules.
  SearchConfig Policy() const;
  // What the policy weighs side views with: the time model, the walk between two stops (0 when
  // either is unknown), the number of objects looked at at each stop and, where known, each stop's
  // objects with what they hide from its waypoint's looks (StopObjects; none: stops are weighed
  // whole, at the detector's miss rate).
  SearchCosts Costs(std::function<double(const std::string&, const std::string&)> distance_m,
                    std::map<std::string, int> objects_at,
                    std::map<std::string, std::vector<StopObject>> stop_objects = {}) const;
};

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_SEARCH_SPEC_H_
