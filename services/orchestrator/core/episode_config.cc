#include "services/orchestrator/core/episode_config.h"

#include "services/planning/core/planner.h"

namespace losae::orchestrator {

std::vector<std::string> MethodNames() { return planning::ObjectiveNames(); }

absl::Status EpisodeConfig::Validate() const {
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return absl::InvalidArgumentError("min_confidence must be in [0, 1]");
  if (absl::Status s = search.Validate(); !s.ok()) return s;
  if (absl::Status s = confirmation.Validate(); !s.ok()) return s;
  if (absl::Status s = visibility.Validate(); !s.ok()) return s;
  if (absl::Status s = memory_trust.Validate(); !s.ok()) return s;
  if (memory_policy.gone_after_misses < 1 || memory_policy.history_per_object < 1)
    return absl::InvalidArgumentError(
        "memory_gone_after_misses and the history per object must be at least 1");
  if (unsearched_stops_in_a_row < 1)
    return absl::InvalidArgumentError("unsearched_stops_in_a_row must be at least 1");
  if (found_image_max_bytes < 0 || found_image_max_bytes > (1 << 20))
    return absl::InvalidArgumentError("found_image_max_bytes must be within 0..1048576");
  if (!(approach_standoff_m > 0 && approach_standoff_m < 0.5)) {
    return absl::InvalidArgumentError(
        "approach_standoff_m must be in (0, 0.5): the target counts as reached within 0.5 m");
  }
  if (!(found_prior_weight >= 0 && found_prior_weight < 1))
    return absl::InvalidArgumentError("found_prior_weight must be in [0, 1)");
  if (plan_budget_ms < 0) return absl::InvalidArgumentError("plan_budget_ms must be >= 0");
  if (found_prior_half_life <= absl::ZeroDuration())
    return absl::InvalidArgumentError("found_prior_half_life must be positive");
  if (live_event_period <= absl::ZeroDuration())
    return absl::InvalidArgumentError("live_event_period must be positive");
  if (absl::Status s = calibration.Validate(); !s.ok()) return s;
  if (calibration_min_episodes < 1 || calibration_max_episodes < calibration_min_episodes) {
    return absl::InvalidArgumentError(
        "calibration_min_episodes must be >= 1 and calibration_max_episodes >= it");
  }
  return absl::OkStatus();
}

search::SearchSpec SpecFor(const EpisodeConfig& config, const v1::FindObjectRequest& request) {
  search::SearchSpec spec = config.search;
  if (request.has_stop_mass()) spec.stop_mass = request.stop_mass();
  if (request.coverage() == v1::COVERAGE_REMEMBERED_PLACES)
    spec.coverage = search::Coverage::kRememberedPlaces;
  else if (request.coverage() == v1::COVERAGE_EVERY_WAYPOINT)
    spec.coverage = search::Coverage::kEveryWaypoint;
  spec.replan = request.replan();
  spec.revisit_searched = planning::WeighsStopsByProbability(request.method());
  if (!request.side_views().empty()) {
    if (absl::StatusOr<search::SideViews> asked = search::ParseSideViews(request.side_views());
        asked.ok()) {
      spec.side_views = *asked;
    }
  }
  return spec;
}

double MinConfidenceFor(const EpisodeConfig& config, const v1::FindObjectRequest& request) {
  return request.has_min_confidence() ? request.min_confidence() : config.min_confidence;
}

}  // namespace losae::orchestrator
