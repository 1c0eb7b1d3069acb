// The evaluation harness's core: trials × starts × methods on world files, each episode walked
// offline on the graph (Table 2: path efficiency) or run through the orchestrator on the simulator
// (Table 1: success rate and SPL), the per-method figures with 95 % confidence intervals, and the
// outputs (results.json, report.md, PNG plots).
#ifndef LOSAE_TOOLS_EVAL_EVALUATION_H_
#define LOSAE_TOOLS_EVAL_EVALUATION_H_

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/world/world.h"

namespace losae::eval {

struct Method {
  std::string
      objective;  // losae | expected_distance | room_search | hottest_object | hottest_waypoint
  bool replan = false;
  std::string name() const { return replan ? objective + "+replan" : objective; }
};
// "losae,expected_distance+replan" → methods; INVALID_ARGUMENT naming an unknown one.
absl::StatusOr<std::vector<Method>> ParseMethods(const std::string& list);

// The trial's own start (unless "random"), then seeded random waypoints until there are k; the same
// seed gives the same starts.
std::vector<std::string> TrialStarts(const world::World& world, int trial, int k, uint64_t seed);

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
};

struct MethodSummary {
  int episodes = 0;
  double sr = 0, sr_ci = 0;
  double spl = 0, spl_ci = 0;
  double pe_mean = 0, pe_std = 0, pe_ci = 0;
  double mean_distance_m = 0;
  double mean_stops = 0;
};
std::map<std::string, MethodSummary> Summarize(const std::vector<EpisodeResult>& episodes,
                                               const std::vector<Method>& methods);

// p(target | label), p(target in room), similarity(target, label): what reasoning gives.
struct Reasoner {
  std::function<absl::StatusOr<std::map<std::string, double>>(const std::string&,
                                                              const std::vector<std::string>&)>
      score_objects, score_rooms, similarity;
};

struct OfflineOptions {
  double stop_mass = 0.95;
  // The detector misses the target at its stop with this probability (seeded per episode);
  // re-planning keeps this share of an empty stop's probability.
  double miss_rate = 0.0;
  uint64_t seed = 1;
  // The heuristic solver's budget per plan (problems too large for the exact solver).
  int plan_budget_ms = 10;
  // Larger problems go to the heuristic (within 1 % of exact at n = 14 in the planning benchmark).
  int exact_max_stops = 16;
};

// One offline episode: the plan for `method` from `start`, walked stop by stop until the target's
// waypoint is searched (and the detector does not miss it) or the give-up rule ends the search.
absl::StatusOr<EpisodeResult> RunOfflineEpisode(const world::World& world, int trial,
                                                const std::string& start, const Method& method,
                                                Reasoner& reasoner, const OfflineOptions& options);

struct Outputs {
  std::string mode;
  std::string backend;
  std::vector<std::string> worlds;
  std::vector<Method> methods;
  std::vector<EpisodeResult> episodes;  // in a fixed order
};
std::string ResultsJson(const Outputs& outputs);
std::string ReportMarkdown(const Outputs& outputs);
// pe.png, spl.png and per_trial.png in `dir`.
absl::Status WritePlots(const Outputs& outputs, const std::string& dir);

}  // namespace losae::eval

#endif  // LOSAE_TOOLS_EVAL_EVALUATION_H_
