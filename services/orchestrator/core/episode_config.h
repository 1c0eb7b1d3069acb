// What an episode runs with: the orchestrator's flags (EpisodeConfig, whose search is one
// search::SearchSpec) and, per FindObject request, the spec its overrides make.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_CONFIG_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_CONFIG_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "common/search/belief.h"
#include "common/search/calibration.h"
#include "common/search/confirmation.h"
#include "services/orchestrator/core/memory_update.h"
#include "services/orchestrator/core/object_memory.h"
#include "common/search/search_spec.h"
#include "losae/v1/orchestrator.pb.h"

namespace losae::orchestrator {

struct EpisodeConfig {
  double min_confidence = 0.8;  // the paper's threshold
  // The search: give-up mass, side views, the one time model (the detector's miss rate with it)
  // and the looks' geometry.
  search::SearchSpec search;
  // A detection of the target is a candidate until a second look confirms it.
  search::ConfirmationConfig confirmation;
  // This many stops in a row not searched for one cause (navigation failed, no image, perception
  // read no frame, the robot unreachable) fail the episode with that cause: a robot that cannot
  // search does not walk the whole farm first. Each such stop is skipped, not counted as searched.
  int unsearched_stops_in_a_row = 3;
  // The front of the robot ends this far from the target when it walks up to it (within the
  // paper's ε = 0.5 m, close enough to grasp; the body centre is half a body length farther).
  double approach_standoff_m = 0.4;
  // Where a target was last found weighs in with this share, halving every half-life.
  double found_prior_weight = 0.6;
  // The heuristic planner's budget for each plan and re-plan; 0: the planning service's default.
  int plan_budget_ms = 0;
  absl::Duration found_prior_half_life = absl::Hours(24);
  // The picture of the find: a JPEG crop around the target's detection, at most this many bytes,
  // in the event that reports the find and in Episode.found_image (and, when a grasp fails, the
  // view before it in Episode.grasp_image). 0: none.
  int found_image_max_bytes = 64 * 1024;
  // While the robot walks, a live event (pose, route left, seconds left) at most this often.
  absl::Duration live_event_period = absl::Milliseconds(200);
  // The belief's calibration before a farm has its own: chosen on the development farms
  // (`losae-eval --fit-calibration`, README), never on the farms it is measured on.
  search::BeliefCalibration calibration = search::DevelopmentCalibration();
  // A farm's own calibration is fitted on its newest SUCCEEDED episodes once this many are kept.
  int calibration_min_episodes = 10;
  int calibration_max_episodes = 200;
  // Off: the global calibration for every episode and no samples kept (an ablation; tests whose
  // episodes must not learn from each other).
  bool learn_calibration = true;
  // Whose time model the episode learns and uses (the robot's address); with learn_times off the
  // documented defaults price every episode and nothing is learned (an ablation, and for an
  // instant simulator, whose clock measures the computer rather than a robot).
  std::string robot_key;
  bool learn_times = true;
  // Every look of a search updates the object memory: what it shows is seen (added, refreshed,
  // re-anchored when it was missing elsewhere), what it should have shown and did not is missed;
  // objects gone are left out of the belief. Off: the memory is the exploration's (measured
  // against it on changing farms in the README).
  bool update_memory = true;
  VisibilityConfig visibility;
  MemoryPolicy memory_policy;
  // How much a remembered object counts as a neighbour by its age and misses.
  search::MemoryTrust memory_trust;

  absl::Status Validate() const;
};

// The search methods FindObject accepts: the planning objectives (planning::ObjectiveNames()).
std::vector<std::string> MethodNames();

// The episode's search: the configured spec with the request's overrides (stop_mass, replan,
// side_views) and its method's trait. The request was validated (ValidateFind).
search::SearchSpec SpecFor(const EpisodeConfig& config, const v1::FindObjectRequest& request);

// The detection threshold of the request, or the configured one.
double MinConfidenceFor(const EpisodeConfig& config, const v1::FindObjectRequest& request);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_CONFIG_H_
