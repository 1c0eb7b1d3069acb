#include "services/planning/core/stop_planner.h"

namespace losae::planning {

absl::StatusOr<std::vector<search::OrderedStop>> InProcessStopPlanner::Plan(
    const search::PlanInput& input) {
  PlanQuery query = base_;
  query.start_waypoint_id = input.start_waypoint_id;
  query.objects.clear();
  for (const search::Candidate& c : input.objects)
    query.objects.push_back({c.label, c.waypoint_id, c.probability});
  // The planner orders every stop; the policy applies the give-up rule as stops are searched.
  query.params.stop_mass = 1.0;
  absl::StatusOr<planning::Plan> plan = planner_->PlanSearch(*graph_, query);
  if (!plan.ok()) return plan.status();
  std::vector<search::OrderedStop> stops;
  for (const PlannedStop& stop : plan->stops) stops.push_back({stop.waypoint_id, stop.score});
  return stops;
}

}  // namespace losae::planning
