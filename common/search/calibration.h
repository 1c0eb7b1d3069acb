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

// One finished episode: the belief it started from (before calibration) and the waypoint the
// target was found at.
struct CalibrationSample {
  std::vector<Candidate> belief;
  std::string true_waypoint;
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

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_CALIBRATION_H_
