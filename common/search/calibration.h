// Calibration of the belief a search starts from: reasoning's p(target | object) are scores, and
// how sharp they should be depends on the scorer and on the farm. A power and a mix,
//   p'(o) = (1 − mix) · p(o)^exponent / Σ p^exponent + mix / n,
// chosen to maximise the log-probability the belief gave the waypoint where the target really was
// (over finished episodes). The order of the objects is kept; only how far the search trusts the
// top of the belief changes. Pure.
#ifndef LOSAE_COMMON_SEARCH_CALIBRATION_H_
#define LOSAE_COMMON_SEARCH_CALIBRATION_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "common/search/search_policy.h"

namespace losae::search {

struct BeliefCalibration {
  // 1 and 0: the belief as reasoning gave it.
  double exponent = 1.0;
  double mix = 0.0;
  // The finished episodes it was fitted on (0: not fitted on this farm).
  int episodes = 0;

  absl::Status Validate() const;
};

// The candidates with their probabilities calibrated (same order, same total).
std::vector<Candidate> Calibrate(const std::vector<Candidate>& candidates,
                                 const BeliefCalibration& calibration);

// One finished episode: the belief it started from (before calibration), the waypoint the
// target was found at, and how often that waypoint had been searched in vain before the find.
struct CalibrationSample {
  std::vector<Candidate> belief;
  std::string true_waypoint;
  int vain_searches = 0;
};

// The grid the fit searches (exponent in steps, each mix).
struct CalibrationGrid {
  double min_exponent = 0.25;
  double max_exponent = 3.0;
  double exponent_step = 0.05;
  std::vector<double> mixes = {0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3};
};

// Mean log of the calibrated mass on each sample's true waypoint (floored at 1e-6); samples whose
// true waypoint had no remembered object are left out (no calibration of the objects moves mass
// there: that is the coverage tail's unremembered share).
double MeanLogLikelihood(const std::vector<CalibrationSample>& samples,
                         const BeliefCalibration& calibration);

// The grid point of highest MeanLogLikelihood (ties: the one nearest the identity), with
// `episodes` the usable samples. The identity when no sample is usable.
BeliefCalibration FitCalibration(const std::vector<CalibrationSample>& samples,
                                 const CalibrationGrid& grid = {});

// The calibration of the offline scorer's belief chosen on the development farms (the project's
// worlds and the generated development set; README, "Calibration"): what the orchestrator and
// losae-eval use until a farm has its own.
BeliefCalibration DevelopmentCalibration();

// What a farm's search uses: `global` (chosen on the development farms) until `min_episodes` of
// the farm's samples are usable, then the farm's own fit shrunk towards `global` as if `global`
// rested on `prior_episodes` samples (log exponent and mix weighed by count): a handful of
// searches for the same few things must not swing the belief.
BeliefCalibration FarmCalibration(const std::vector<CalibrationSample>& samples,
                                  const BeliefCalibration& global, int min_episodes,
                                  int prior_episodes = 20);

// The search's two tail masses: the chance that the target lies by no remembered object
// (SearchConfig::unremembered_mass) and that a look at its stop misses it (TimeModel::miss_rate).
// They decide how soon the search looks round places nothing points at or looks at a stop again,
// and how long a tail the ETA's distribution has: priors a farm starts from, then what its own
// finished episodes show (measured: with the priors' tenth each, the first estimate's p90 held the
// actual time in every episode on 13 of 15 farms, where first looks saw the target in 0.98-1.00
// of episodes and every target lay by a remembered object).
struct SearchTail {
  double miss_rate = 0.1;
  double unremembered_mass = 0.1;
  // The finished episodes it rests on (0: the priors, too few yet).
  int episodes = 0;

  absl::Status Validate() const;
};

// What a farm's search uses: `prior` until `min_episodes` samples, then each mass the posterior
// mean of a Beta prior worth `prior_episodes` observations at the prior's value: the unremembered
// mass from how many finds lay at a waypoint the belief had no object at, the miss rate from the
// searches of the finds' waypoints (each sample one that saw the target and `vain_searches` that
// did not). Episodes that ended without a find are not samples: a detector that missed a present
// target everywhere is not counted, so the fit leans low by the few such episodes.
SearchTail FarmTail(const std::vector<CalibrationSample>& samples, const SearchTail& prior,
                    int min_episodes, int prior_episodes = 20);

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_CALIBRATION_H_
