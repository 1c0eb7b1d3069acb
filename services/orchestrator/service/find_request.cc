#include "services/orchestrator/service/find_request.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/runtime/grpc_status.h"
#include "common/search/search_policy.h"
#include "services/planning/core/planner.h"
#include "services/planning/core/solver.h"
#include "services/reasoning/core/label_text.h"

namespace losae::orchestrator {

absl::Status ValidateFind(const v1::FindObjectRequest& r) {
  if (absl::Status s = reasoning::ValidateLabel(r.target_label(), "target_label"); !s.ok())
    return runtime::WithFieldViolation(s, "target_label", s.message());
  if (absl::StripAsciiWhitespace(r.target_label()).empty()) {
    return runtime::InvalidField("target_label", "target_label: only white space");
  }
  if (!r.method().empty()) {
    const std::vector<std::string> methods = planning::ObjectiveNames();
    if (std::find(methods.begin(), methods.end(), r.method()) == methods.end()) {
      return runtime::InvalidField(
          "method", absl::StrCat("unknown method \"", r.method(), "\" (known: ",
                                 absl::StrJoin(methods, ", "), ")"));
    }
  }
  if (r.has_min_confidence() && !(r.min_confidence() >= 0 && r.min_confidence() <= 1)) {
    return runtime::InvalidField("min_confidence", "min_confidence must be in [0, 1]");
  }
  if (r.has_stop_mass() && !(r.stop_mass() > 0 && r.stop_mass() <= 1)) {
    return runtime::InvalidField("stop_mass", "stop_mass must be in (0, 1]");
  }
  if (r.has_max_distance_m() && !(r.max_distance_m() >= 0 && std::isfinite(r.max_distance_m())))
    return runtime::InvalidField("max_distance_m", "max_distance_m must be a finite number >= 0 (0: none)");
  if (r.has_max_seconds() && !(r.max_seconds() >= 0 && std::isfinite(r.max_seconds())))
    return runtime::InvalidField("max_seconds", "max_seconds must be a finite number >= 0 (0: none)");
  if (!v1::Coverage_IsValid(r.coverage())) {
    return runtime::InvalidField(
        "coverage", absl::StrCat("unknown coverage ", r.coverage(),
                                 " (COVERAGE_EVERY_WAYPOINT or COVERAGE_REMEMBERED_PLACES)"));
  }
  if (const std::vector<std::string> solvers = planning::SolverNames();
      !r.solver().empty() && std::find(solvers.begin(), solvers.end(), r.solver()) == solvers.end()) {
    return runtime::InvalidField("solver", absl::StrCat("unknown solver \"", r.solver(), "\" (",
                                                        absl::StrJoin(solvers, ", "), ")"));
  }
  if (!r.side_views().empty() && !search::ParseSideViews(r.side_views()).ok()) {
    return runtime::InvalidField("side_views",
                                 absl::StrCat("unknown side_views \"", r.side_views(), "\" (",
                                              search::kSideViewsChoices, ")"));
  }
  if (r.waypoint_ids_size() > kMaxShareWaypoints) {
    return runtime::InvalidField("waypoint_ids",
                                 absl::StrCat("waypoint_ids: ", r.waypoint_ids_size(),
                                              " waypoints, at most ", kMaxShareWaypoints));
  }
  std::set<std::string> seen;
  for (const std::string& id : r.waypoint_ids()) {
    if (id.empty()) return runtime::InvalidField("waypoint_ids", "waypoint_ids: an empty id");
    if (!seen.insert(id).second) {
      return runtime::InvalidField("waypoint_ids",
                                   absl::StrCat("waypoint_ids: \"", id, "\" twice"));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateShare(const v1::FindObjectRequest& r, const world::WaypointGraph& map) {
  for (const std::string& id : r.waypoint_ids()) {
    if (!map.IndexOf(id).has_value()) {
      return runtime::InvalidField(
          "waypoint_ids", absl::StrCat("waypoint_ids: the robot's map has no waypoint \"", id,
                                       "\" (it has ", map.size(), ")"));
    }
  }
  return absl::OkStatus();
}

}  // namespace losae::orchestrator
