// The evaluation harness's core: trials × starts × methods on world files, each episode walked
// offline on the graph (Table 2: path efficiency) or run through the orchestrator on the simulator
// (Table 1: success rate and SPL), the per-method figures with 95 % confidence intervals, and the
// outputs (results.json, report.md, PNG plots).
#ifndef LOSAE_TOOLS_EVAL_EVALUATION_H_
#define LOSAE_TOOLS_EVAL_EVALUATION_H_

#include <cstdint>
#include <functional>
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/search/offline_episode.h"
#include "common/world/world.h"

namespace losae::eval {

// What a method believes before the search: reasoning's probabilities, or one of the two references
// that share the default's planner and give-up rule — `uniform` (every stop equally likely: a tour
// with no semantics) and `oracle` (all mass on the target's waypoint: PE 1 by construction).
using Belief = search::BeliefSource;

struct Method {
  std::string label;      // as named: "default", "uniform", "losae+replan", ...
  std::string objective;  // a planning objective (planning::ObjectiveNames())
  bool replan = false;
  Belief belief = Belief::kReasoning;
  // Sim: above 1, the search of a fleet of this many robots (losae-fleet) instead of one robot's.
  int robots = 1;
  const std::string& name() const { return label; }
  search::MethodTraits traits() const { return {objective, replan, belief}; }
};
// "default,uniform,losae+replan" → methods; INVALID_ARGUMENT naming an unknown one. `default` is
// the product's default search (planning::kDefaultObjective).
absl::StatusOr<std::vector<Method>> ParseMethods(const std::string& list);

// The trial's own start (unless "random"), then seeded random waypoints until there are k; the same
// seed gives the same starts.
std::vector<std::string> TrialStarts(const world::World& world, int trial, int k, uint64_t seed);

// --move-neighbours: the object a trial's target sits beside (the nearest one remembered at its
// waypoint) carried, after the exploration, to another waypoint chosen by the seed, at the
// offset it had from its own; the target goes with it. The memory (world.objects) is what the
// exploration saw; the trial now says where the target really is.
struct NeighbourMove {
  std::string label;
  int marker_id = -1;
  std::string from_waypoint;
  std::string to_waypoint;
  std::array<double, 3> object_xyz = {0, 0, 0};  // where it stands now
};
// Moves each trial's neighbour in `world` (its trials are rewritten; a trial with no object at
// its waypoint keeps its target and gets nullopt). One entry per trial.
std::vector<std::optional<NeighbourMove>> MoveNeighbours(world::World* world, uint64_t seed);

// --churn: one change to a farm between two episodes (the simulator's RemoveObject by label, then
// PlaceObject for a move or an add).
struct ChurnOp {
  enum class Kind { kMove, kRemove, kAdd };
  Kind kind = Kind::kMove;
  std::string label;
  std::string waypoint;                   // where it now stands (move, add)
  std::array<double, 3> xyz = {0, 0, 0};  // map frame
  int marker_id = -1;
};
// The day's changes before episode `episode` of a farm: about `fraction` of the objects on it
// (`farm`, updated), each of a label found once on it and no trial's target: half of them moved
// to another waypoint (0.8-2 m from it, as things are put down), a quarter removed, and a quarter
// put back, elsewhere, among those removed before (new to a memory that saw it go) — a move
// when none was. An object a trial's target sits beside is moved, never taken away (what lies
// by it goes where it goes: TrialOnChurnedFarm). Seeded by (seed, farm, episode).
std::vector<ChurnOp> ChurnFarm(const world::World& world, std::vector<world::Object>* farm,
                               std::vector<world::Object>* removed, double fraction,
                               uint64_t seed, int episode);
// The label of the object trial `trial`'s target sits beside (the nearest at its waypoint on the
// farm as explored); empty when none.
std::string TrialNeighbour(const world::World& world, int trial);
// Under --churn, where trial `trial`'s target lies today: beside its neighbour (the object
// nearest it at its waypoint on the farm as explored), at the same offset, wherever that stands
// now (a thing left by the desk is by the desk); where it was when the neighbour stayed or was
// taken away (it is not, by ChurnFarm). Never within 0.6 m of a waypoint (under a robot standing
// there): on the neighbour's other side instead.
world::Trial TrialOnChurnedFarm(const world::World& world, int trial,
                                const std::vector<world::Object>& farm_now);
// Under --churn, whether `remembered` (the memory as an episode starts) holds trial `trial`'s
// neighbour (TrialNeighbour) within `radius_m` of where it stands on `farm` today: the episodes
// whose belief could point at the target's place, told apart from those whose neighbour was moved
// since a look last saw it. nullopt when the trial has no neighbour or its label is not on the
// farm exactly once.
std::optional<bool> NeighbourRemembered(const world::World& world, int trial,
                                        const std::vector<world::Object>& farm,
                                        const std::vector<world::Object>& remembered,
                                        double radius_m = 0.5);
// How right a memory is about the farm: the share of the remembered objects with an object of
// their label on the farm within `radius_m` (precision), and of the farm's objects with a
// remembered one of their label within it (recall); -1 for none to count.
struct MemoryScore {
  double precision = -1;
  double recall = -1;
  // What the figures count against it, each "label@waypoint (x, y)": remembered objects with no
  // object of their label near (wrong), and the farm's objects with no remembered one (missed).
  std::vector<std::string> wrong = {};
  std::vector<std::string> missed = {};
};
MemoryScore ScoreMemory(const std::vector<world::Object>& farm,
                        const std::vector<world::Object>& remembered, double radius_m = 0.5);

struct TimeLeftSample {
  double estimate_s = 0;  // seconds_left (the median)
  double actual_s = 0;    // under the time model
  double p90_s = -1;      // seconds_left_p90; -1 when the event had none
  double wall_s = -1;     // by the clock, from the event to the episode's end; -1 unknown
  double expected_error_s = -1;  // seconds_left_expected_error; -1 when the event had none
};

struct EpisodeResult {
  std::string world;
  int trial = 0;
  std::string start;
  std::string target;
  std::string method;
  bool found = false;
  double distance_m = 0;  // walked until found (or until the search ended)
  double shortest_m = 0;  // p_s
  double pe = 0;
  double spl = 0;
  int stops_visited = 0;
  // Offline: the time the search took under the planner's time model (walking at its speed, each
  // stop's scan); the figure the default search minimises in expectation. Sim: the simulator's
  // clock (GroundTruth.clock_seconds) of the robot that found the target when the episode ended,
  // or of the busiest robot when none did.
  double seconds = 0;
  // The stops of the first plan, in order (offline and sim plan alike: the same policy).
  std::vector<std::string> first_plan = {};
  // Whether the target's waypoint was searched, and whether the target was seen there on the
  // first visit (first_pass_detection_rate); sim mode fills both.
  bool target_stop_searched = false;
  bool seen_on_first_visit = false;
  // Sim mode: the same episode walked offline (the same policy, the detector model instead of the
  // rendered robot); distance -1 when it could not be run.
  double offline_distance_m = -1;
  std::vector<std::string> offline_first_plan = {};
  // Sim mode: the orchestrator priced the episode by times it learned from the robot
  // (Episode.time_model has walks or scans), and the walking speed it priced with.
  bool times_learned = false;
  double priced_walk_speed_mps = 0;
  // Sim mode: the orchestrator marked the episode degraded (reasoning fell back, perception
  // skipped stops, ...).
  bool degraded = false;
  // Not found, and not NOT_FOUND either: the search could not search every place it had to (the
  // orchestrator's FAILED, or the offline walk judged by the same rule, search::JudgeEnd).
  bool failed = false;
  // Sim mode: SUCCEEDED, but not at the target — the robot declared the find on the wrong object
  // or place (false_find_rate); and how many candidates a second look rejected.
  bool false_find = false;
  int unconfirmed_finds = 0;
  // Sim mode: the memory against the farm after the episode (ScoreMemory; trial targets left
  // out); -1 when not measured.
  double memory_precision = -1;
  double memory_recall = -1;
  std::vector<std::string> memory_wrong = {};
  std::vector<std::string> memory_missed = {};
  // Sim mode under --churn: whether the memory held the trial's neighbour where it stood as the
  // episode started (NeighbourRemembered); unset when not measured.
  std::optional<bool> neighbour_remembered = std::nullopt;
  // Sim mode with --refresh-between: the metres the refresh after the episode walked; -1 without.
  double refresh_m = -1;
  // Sim mode: the events' seconds_left, each beside what the episode then took under the same time
  // model (the rest of its walk at the walking speed, the scans of the stops it searched after the
  // event); the first is the estimate of the first plan. Terminal events are left out.
  std::vector<TimeLeftSample> time_left = {};
  // The belief the search started from, per waypoint (summed over its remembered objects,
  // normalised), and where the target really was: what calibration is measured on. Empty belief
  // when the episode did not say.
  std::map<std::string, double> belief = {};
  std::string true_waypoint = {};
  // Offline, reasoning beliefs: the belief before calibration, and (--learn-online) how many of
  // the farm's earlier episodes the calibration used was fitted on (0: the global one).
  std::vector<search::Candidate> raw_belief = {};
  int calibration_episodes = 0;
};

// How well a method's beliefs mean what they say, over episodes with a belief: the mass put on
// the target's true waypoint and its rank among the waypoints (1 = the likeliest; ties count
// against it), the Brier score (Σ over waypoints of (p − hit)², averaged over episodes) and the
// expected calibration error over `bins` equal bins of p (every waypoint of every belief, and the
// true waypoint at 0 when the belief left it out).
struct CalibrationBin {
  int count = 0;
  double mean_p = 0;
  double hit_rate = 0;
};
struct Calibration {
  int episodes = 0;
  double true_stop_mass = 0;
  double true_stop_rank = 0;
  double brier = 0;
  double ece = 0;
  // The likeliest waypoint's mean p against how often the target was there (ties: the first).
  double top1_confidence = 0;
  double top1_accuracy = 0;
  std::vector<CalibrationBin> bins;
};
Calibration CalibrationOf(const std::vector<const EpisodeResult*>& episodes, int bins = 10);

struct MethodSummary {
  int episodes = 0;
  int degraded_episodes = 0;
  int failed_episodes = 0;
  int false_finds = 0;
  double false_find_rate = 0;
  int unconfirmed_finds = 0;
  double sr = 0, sr_ci = 0;
  double spl = 0, spl_ci = 0;
  double pe_mean = 0, pe_std = 0, pe_ci = 0;
  double mean_distance_m = 0;
  double mean_stops = 0;
  double mean_seconds = 0;
  // Of the episodes whose target stop was searched, the share seen there on the first visit; -1
  // when no episode tells.
  double first_pass_detection_rate = -1;
  // Sim mode, against each episode's offline twin: the largest ratio of the distance walked (the
  // offline distance counted as at least 1 m) and the share whose first plans are the same.
  double worst_sim_offline_ratio = -1;
  double first_plans_agree = -1;
  // Sim mode: mean absolute error of the events' seconds_left, over every event and over the first
  // plan's, and the first plan's mean actual and estimated time; -1 without samples.
  double time_left_mae_s = -1;
  double time_left_first_mae_s = -1;
  double time_left_first_actual_s = -1;
  double time_left_first_estimate_s = -1;
  // Sim mode, first plan's estimate: how often the actual time was at most seconds_left_p90, the
  // median of estimate / actual, and the MAE against the clock (with its mean); -1 without.
  double time_left_p90_coverage = -1;
  double time_left_first_median_ratio = -1;
  double time_left_first_wall_mae_s = -1;
  double time_left_first_wall_actual_s = -1;
  // By the clock: the first estimate's p90 coverage and median ratio, and every estimate's MAE
  // (with the mean actual) and p90 coverage.
  double time_left_first_wall_p90_coverage = -1;
  double time_left_first_wall_median_ratio = -1;
  double time_left_wall_mae_s = -1;
  double time_left_wall_actual_s = -1;
  double time_left_wall_p90_coverage = -1;
  // What the first estimate's own distribution expected its error to be (mean over episodes), and
  // the MAE of the best estimate that knows nothing of each episode — one constant for all, the
  // median of what they took — under the time model and by the clock: the first estimates'
  // MAE stands between the two; -1 without samples.
  double time_left_first_expected_error_s = -1;
  // Sim mode with the memory measured (--churn): its precision and recall after each farm's
  // sequence (the mean over farms of the last episode's), and over every episode; -1 without.
  double memory_precision = -1;
  double memory_recall = -1;
  double memory_precision_mean = -1;
  double memory_recall_mean = -1;
  // Sim mode under --churn: SPL over the episodes whose memory held the target's neighbour where
  // it stood as they started, and over those it did not (NeighbourRemembered), with their counts;
  // -1 for none.
  double spl_neighbour_remembered = -1;
  double spl_neighbour_not_remembered = -1;
  int episodes_neighbour_remembered = 0;
  int episodes_neighbour_not_remembered = 0;
  // Sim mode with --refresh-between: the mean metres of a refresh; -1 without.
  double refresh_mean_m = -1;
  double time_left_first_constant_mae_s = -1;
  double time_left_first_wall_constant_mae_s = -1;
  // Calibration of the method's belief (episodes 0 when none said what it believed).
  Calibration calibration;
};
std::map<std::string, MethodSummary> Summarize(const std::vector<EpisodeResult>& episodes,
                                               const std::vector<Method>& methods);

using Reasoner = search::Reasoner;
// The search, the simulated detector's misses, the seed and the planner's budget.
using OfflineOptions = search::OfflineOptions;

// One offline episode: the orchestrator's search session (common/search) with the planner in
// process, walked on the graph stop by stop until the target's waypoint is searched (and the
// detector does not miss it) or the give-up rule ends the search.
absl::StatusOr<EpisodeResult> RunOfflineEpisode(const world::World& world, int trial,
                                                const std::string& start, const Method& method,
                                                Reasoner& reasoner, const OfflineOptions& options);

// Sim mode: how well exploration remembered a farm. Each placed object is matched to the nearest
// remembered object of its label; the error is the horizontal distance between the two.
struct MemoryAccuracy {
  std::string world;
  int placed = 0;
  int remembered = 0;
  int matched = 0;  // placed objects with a remembered one of their label within 1 m
  double median_error_m = 0;
  double p90_error_m = 0;
};
MemoryAccuracy MeasureMemory(const std::string& world, const std::vector<world::Object>& placed,
                             const std::vector<world::Object>& remembered);

// The calibration samples a method's episodes give (found, with a reasoning belief): its belief
// before calibration and the target's true waypoint, in episode order.
std::vector<search::CalibrationSample> CalibrationSamplesOf(const std::vector<EpisodeResult>& episodes,
                                                            const std::string& method);

// --learn-online, for one method: at each position in a farm's episode order (blocks of `block`
// episodes, averaged over farms), the mass its belief put on the true waypoint under the
// calibration it used (the farm's own, fitted on the farm's earlier trials, once enough) and
// under the global one alone, and how many of those episodes used the farm's own.
struct LearningPoint {
  int first_index = 0;  // 0-based positions of the block's first and last episode in a farm
  int last_index = 0;
  int episodes = 0;
  double used_mass = 0;
  double global_mass = 0;
  int learned = 0;
};
std::vector<LearningPoint> LearningCurve(const std::vector<EpisodeResult>& episodes,
                                         const std::string& method,
                                         const search::BeliefCalibration& global, int block);

struct Outputs {
  std::string mode;
  std::string backend;
  // Sim mode: whether where a target was last found weighed in (off unless --found-prior).
  bool found_prior = false;
  std::vector<std::string> worlds;
  std::vector<Method> methods;
  std::vector<EpisodeResult> episodes;  // in a fixed order
  std::vector<MemoryAccuracy> memory;   // sim mode, one per farm
  // Reasoning's answers to the harness's own ScoreObjects calls, and how many came back degraded
  // (an LLM call failed and the offline scorer stood in), with the first reason.
  int reasoning_answers = 0;
  int reasoning_degraded = 0;
  std::string degraded_example;
  // Offline: the global calibration applied, what --fit-calibration fitted on these episodes, and
  // --learn-online's curve for the default.
  search::BeliefCalibration calibration = {};
  std::optional<search::BeliefCalibration> fitted_calibration = {};
  std::vector<LearningPoint> learning_curve = {};
  // Sim: the faults every episode met (--sim-navigation-failure-rate, --sim-image-error-rate).
  double sim_navigation_failure_rate = 0;
  double sim_image_error_rate = 0;
  // Sim: the camera's misreadings (--sim-false-detection-rate, --sim-lookalike-rate).
  double sim_false_detection_rate = 0;
  double sim_lookalike_rate = -1;  // < 0: the simulator's own
  // Sim: --sim-time-scale (< 0: the simulator's own). At 0 the simulator is instant, and times an
  // orchestrator learns from its wall clock measure the computer, not the simulated robot.
  double sim_time_scale = -1;
};
// Sim: how many episodes were priced by times learned while the simulator was instant
// (Outputs.sim_time_scale 0), and the sentence that says so; 0 and "" otherwise.
int EpisodesPricedByInstantTimes(const Outputs& outputs);
std::string InstantTimesWarning(const Outputs& outputs);
std::string ResultsJson(const Outputs& outputs);
std::string ReportMarkdown(const Outputs& outputs);
// pe.png, spl.png, per_trial.png and calibration.png (the reliability diagram) in `dir`.
absl::Status WritePlots(const Outputs& outputs, const std::string& dir);

}  // namespace losae::eval

#endif  // LOSAE_TOOLS_EVAL_EVALUATION_H_
