#include "common/search/calibration.h"

#include <algorithm>
#include <cmath>

namespace losae::search {
namespace {

constexpr double kMassFloor = 1e-6;

bool Usable(const CalibrationSample& sample) {
  for (const Candidate& c : sample.belief)
    if (c.waypoint_id == sample.true_waypoint) return true;
  return false;
}

double TrueMass(const CalibrationSample& sample, const BeliefCalibration& calibration) {
  double total = 0, on_true = 0;
  for (const Candidate& c : Calibrate(sample.belief, calibration)) {
    total += c.probability;
    if (c.waypoint_id == sample.true_waypoint) on_true += c.probability;
  }
  return total > 0 ? on_true / total : 0.0;
}

}  // namespace

absl::Status BeliefCalibration::Validate() const {
  if (!(exponent > 0) || !std::isfinite(exponent))
    return absl::InvalidArgumentError("calibration exponent must be > 0");
  if (!(mix >= 0 && mix < 1)) return absl::InvalidArgumentError("calibration mix must be in [0, 1)");
  return absl::OkStatus();
}

std::vector<Candidate> Calibrate(const std::vector<Candidate>& candidates,
                                 const BeliefCalibration& calibration) {
  std::vector<Candidate> out = candidates;
  double total = 0, powered = 0;
  for (const Candidate& c : candidates) total += std::max(0.0, c.probability);
  if (out.empty() || !(total > 0)) return out;
  for (Candidate& c : out) {
    c.probability = std::pow(std::max(0.0, c.probability) / total, calibration.exponent);
    powered += c.probability;
  }
  const double n = static_cast<double>(out.size());
  for (Candidate& c : out) {
    const double p = powered > 0 ? c.probability / powered : 1.0 / n;
    c.probability = total * ((1 - calibration.mix) * p + calibration.mix / n);
  }
  return out;
}

double MeanLogLikelihood(const std::vector<CalibrationSample>& samples,
                         const BeliefCalibration& calibration) {
  double sum = 0;
  int n = 0;
  for (const CalibrationSample& s : samples) {
    if (!Usable(s)) continue;
    sum += std::log(std::max(kMassFloor, TrueMass(s, calibration)));
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

BeliefCalibration FitCalibration(const std::vector<CalibrationSample>& samples,
                                 const CalibrationGrid& grid) {
  std::vector<CalibrationSample> usable;
  for (const CalibrationSample& s : samples)
    if (Usable(s)) usable.push_back(s);
  BeliefCalibration best;
  if (usable.empty()) return best;
  double best_ll = MeanLogLikelihood(usable, best);
  double best_distance = 0;
  const int steps =
      static_cast<int>(std::floor((grid.max_exponent - grid.min_exponent) / grid.exponent_step + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double exponent = grid.min_exponent + i * grid.exponent_step;
    for (double mix : grid.mixes) {
      const BeliefCalibration c{exponent, mix, 0};
      const double ll = MeanLogLikelihood(usable, c);
      const double distance = std::abs(std::log(exponent)) + mix;
      if (ll > best_ll + 1e-12 || (std::abs(ll - best_ll) <= 1e-12 && distance < best_distance)) {
        best = c;
        best_ll = ll;
        best_distance = distance;
      }
    }
  }
  best.episodes = static_cast<int>(usable.size());
  return best;
}

// `losae-eval --methods default --fit-calibration` on the 22 development farms (1,830 episodes,
// offline scorer): the belief was timid at the top (top-1 p 0.33, right 0.39).
BeliefCalibration DevelopmentCalibration() { return {2.0, 0.05, 0}; }

BeliefCalibration FarmCalibration(const std::vector<CalibrationSample>& samples,
                                  const BeliefCalibration& global, int min_episodes,
                                  int prior_episodes) {
  BeliefCalibration fit = FitCalibration(samples);
  if (fit.episodes < std::max(1, min_episodes)) {
    BeliefCalibration fallback = global;
    fallback.episodes = 0;
    return fallback;
  }
  const double n = fit.episodes, m = std::max(0, prior_episodes);
  BeliefCalibration shrunk;
  shrunk.exponent =
      std::exp((n * std::log(fit.exponent) + m * std::log(global.exponent)) / (n + m));
  shrunk.mix = (n * fit.mix + m * global.mix) / (n + m);
  shrunk.episodes = fit.episodes;
  return shrunk;
}

absl::Status SearchTail::Validate() const {
  if (!(miss_rate >= 0 && miss_rate < 1))
    return absl::InvalidArgumentError("miss_rate must be in [0, 1)");
  if (!(unremembered_mass >= 0 && unremembered_mass < 1))
    return absl::InvalidArgumentError("unremembered_mass must be in [0, 1)");
  return absl::OkStatus();
}

SearchTail FarmTail(const std::vector<CalibrationSample>& samples, const SearchTail& prior,
                    int min_episodes, int prior_episodes) {
  const int n = static_cast<int>(samples.size());
  if (n == 0 || n < min_episodes) {
    SearchTail fallback = prior;
    fallback.episodes = 0;
    return fallback;
  }
  const double m = std::max(0, prior_episodes);
  double unremembered = 0, searches = 0, misses = 0;
  for (const CalibrationSample& s : samples) {
    unremembered += !Usable(s);
    misses += std::max(0, s.vain_searches);
    searches += 1 + std::max(0, s.vain_searches);
  }
  SearchTail tail;
  tail.unremembered_mass = (unremembered + m * prior.unremembered_mass) / (n + m);
  tail.miss_rate = (misses + m * prior.miss_rate) / (searches + m);
  tail.episodes = n;
  return tail;
}

}  // namespace losae::search
