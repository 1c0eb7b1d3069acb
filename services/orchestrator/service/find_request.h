// FindObject's request checks, apart from the service so that they are unit-tested and fuzzed
// (tests/fuzz/find_request_fuzz.cc) without a server.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_SERVICE_FIND_REQUEST_H_
#define LOSAE_SERVICES_ORCHESTRATOR_SERVICE_FIND_REQUEST_H_

#include "absl/status/status.h"
#include "common/world/graph.h"
#include "losae/v1/orchestrator.pb.h"

namespace losae::orchestrator {

inline constexpr int kMaxShareWaypoints = 4096;

// INVALID_ARGUMENT naming the field: the target label, the method (a planning objective), the
// confidence and stop mass, the solver, the side-view policy and the share's waypoint ids (none
// empty or repeated, at most kMaxShareWaypoints).
absl::Status ValidateFind(const v1::FindObjectRequest& request);
// INVALID_ARGUMENT naming a waypoint of the share the robot's map does not have.
absl::Status ValidateShare(const v1::FindObjectRequest& request, const world::WaypointGraph& map);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_SERVICE_FIND_REQUEST_H_
