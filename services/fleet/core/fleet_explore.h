// A fleet's exploration: the waypoints split between the robots that answer (nearest first,
// every robot kept busy), each robot's share explored by its orchestrator at once, and what a
// robot that fails leaves swept by the others.
#ifndef LOSAE_SERVICES_FLEET_CORE_FLEET_EXPLORE_H_
#define LOSAE_SERVICES_FLEET_CORE_FLEET_EXPLORE_H_

#include <functional>
#include <vector>

#include "absl/status/status.h"
#include "common/search/time_left.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/fleet/core/fleet_search.h"

namespace losae::fleet {

// Runs to the end: every event to `on_event` (one call at a time), the robots' tagged with
// their name, the fleet's own (the split, then the outcome, `done`) untagged. OK once every
// waypoint asked for was swept; INVALID_ARGUMENT for a waypoint the map lacks, UNAVAILABLE when
// no orchestrator gives the farm, FAILED_PRECONDITION when no robot can explore, and the last
// robot's error when waypoints are left that no robot could sweep.
absl::Status ExploreWithFleet(const std::vector<FleetMember>& robots,
                              const v1::ExploreRequest& request, const search::TimeModel& time,
                              const std::function<void(const v1::ExploreEvent&)>& on_event);

}  // namespace losae::fleet

#endif  // LOSAE_SERVICES_FLEET_CORE_FLEET_EXPLORE_H_
