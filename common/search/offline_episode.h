// One search episode walked offline on a world file: the orchestrator's search session (the same
// SearchSpec, belief, policy and distances), with the planner in process and a detector model in
// place of the robot's camera. The evaluator's PE table and the offline scorer's tuner both walk
// it. Pure: the planner comes from the caller's factory (planning's in-process planner).
#ifndef LOSAE_COMMON_SEARCH_OFFLINE_EPISODE_H_
#define LOSAE_COMMON_SEARCH_OFFLINE_EPISODE_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/search/belief.h"
#include "common/search/calibration.h"
#include "common/search/search_policy.h"
#include "common/search/search_spec.h"
#include "common/world/world.h"

namespace losae::search {

// p(target | label), p(target in room), similarity(target, label): what reasoning gives. Each
// takes the target, the labels and the places (labels remembered together; only score_objects
// uses them).
struct Reasoner {
  using Fn = std::function<absl::StatusOr<std::map<std::string, double>>(
      const std::string&, const std::vector<std::string>&,
      const std::vector<std::vector<std::string>>&)>;
  Fn score_objects, score_rooms, similarity;
};

// A method's traits: the planning objective, whether it re-plans after an empty stop, and the
// belief it starts from.
struct MethodTraits {
  std::string objective;
  bool replan = false;
  BeliefSource belief = BeliefSource::kReasoning;
};

// What an offline planner is asked to plan with, beyond each plan's start and candidates.
struct OfflinePlanSetup {
  std::string objective;
  TimeModel time;
  int plan_budget_ms = 10;
  int exact_max_stops = 16;
  // Room Search only: p(target in room), and each waypoint's best similarity.
  std::map<std::string, double> rooms;
  std::map<std::string, double> similarity;
};

// Makes the planner of one offline episode on a world (planning::InProcessPlannerFactory).
class OfflinePlannerFactory {
 public:
  virtual ~OfflinePlannerFactory() = default;
  virtual absl::StatusOr<std::unique_ptr<StopPlanner>> Make(const world::World& world,
                                                            const OfflinePlanSetup& setup) = 0;
  // Whether `objective` weighs each stop by its probability (it may send the robot back to a
  // searched stop on a re-plan).
  virtual bool WeighsStopsByProbability(const std::string& objective) const = 0;
};

struct OfflineOptions {
  // The search: its give-up mass, side views, time model and detector miss rate (what the search
  // assumes of the detector); replan and revisit_searched come from the method.
  SearchSpec spec;
  // The simulated detector misses the target at its stop with this probability (seeded per
  // episode).
  double miss_rate = 0.0;
  uint64_t seed = 1;
  // The heuristic solver's budget per plan (problems too large for the exact solver).
  int plan_budget_ms = 10;
  // Larger problems go to the heuristic (within 1 % of exact at n = 14 in the planning benchmark).
  int exact_max_stops = 16;
  // Applied to a reasoning belief (as the orchestrator applies its farm's calibration).
  BeliefCalibration calibration;
};

struct OfflineEpisode {
  bool found = false;
  // Not found and the search could not search every place it had to (search::JudgeEnd, the
  // orchestrator's rule): FAILED rather than NOT_FOUND. Offline every visit is searched, so this
  // stays false unless the rule changes; the evaluation counts it beside the orchestrator's.
  bool failed = false;
  double distance_m = 0;  // walked until found (or until the search ended)
  double shortest_m = 0;  // from the start to the target's waypoint
  double pe = 0;
  double spl = 0;
  int stops_visited = 0;
  // The time the search took under the time model (walking, each stop's scan).
  double seconds = 0;
  std::vector<std::string> first_plan;
  // The belief the search started from: each waypoint's share (its remembered objects' summed
  // p(target | object), normalised).
  std::map<std::string, double> belief;
  // The reasoning belief before calibration (what a calibration sample keeps); empty for the
  // references.
  std::vector<Candidate> raw_belief;
};

// Walks trial `trial` of `world` from `start` with `method`: until the target's waypoint is
// searched (and the detector does not miss it) or the give-up rule ends the search. `label` names
// the method in the episode's seed (the same label, the same misses).
absl::StatusOr<OfflineEpisode> RunOfflineEpisode(const world::World& world, int trial,
                                                 const std::string& start,
                                                 const MethodTraits& method,
                                                 const std::string& label, Reasoner& reasoner,
                                                 const OfflineOptions& options,
                                                 OfflinePlannerFactory& planners);

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_OFFLINE_EPISODE_H_
