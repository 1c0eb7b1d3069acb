#include "common/search/time_left.h"

#include <algorithm>
#include <cmath>

#include "common/search/look_plan.h"

namespace losae::search {

absl::Status TimeModel::Validate() const {
  if (!(walk_speed_mps > 0) || !std::isfinite(walk_speed_mps))
    return absl::InvalidArgumentError("walk_speed_mps must be > 0");
  if (!(scan_seconds_per_stop >= 0) || !(scan_seconds_per_object >= 0) ||
      !std::isfinite(scan_seconds_per_stop) || !std::isfinite(scan_seconds_per_object)) {
    return absl::InvalidArgumentError(
        "scan_seconds_per_stop and scan_seconds_per_object must be >= 0");
  }
  if (!(find_seconds >= 0) || !std::isfinite(find_seconds))
    return absl::InvalidArgumentError("find_seconds must be >= 0");
  if (!(miss_rate >= 0 && miss_rate < 1))
    return absl::InvalidArgumentError("miss_rate must be in [0, 1)");
  return absl::OkStatus();
}

SecondsLeft SecondsLeftDistribution(const TimeModel& model, const std::vector<LegAhead>& ahead,
                                    bool return_home) {
  const double detect = 1.0 - model.miss_rate;
  double elapsed = 0;     // until the end of the current stop's scan
  double found_mass = 0;  // P(found at one of the stops so far)
  std::vector<std::pair<double, double>> outcomes;  // (seconds, probability)
  for (const LegAhead& leg : ahead) {
    elapsed += std::max(0.0, leg.walk_m) / model.walk_speed_mps +
               (leg.look_s.has_value() ? std::max(0.0, *leg.look_s)
                                       : ScanSeconds(model, std::max(0, leg.objects)));
    const double found_here = std::clamp(detect * leg.probability, 0.0, 1.0 - found_mass);
    outcomes.push_back(
        {elapsed + model.find_seconds + (return_home ? std::max(0.0, leg.home_m) / model.walk_speed_mps : 0.0),
         found_here});
    found_mass += found_here;
  }
  outcomes.push_back({elapsed, 1.0 - found_mass});
  SecondsLeft left;
  for (const auto& [seconds, p] : outcomes) left.mean += p * seconds;
  std::sort(outcomes.begin(), outcomes.end());
  auto quantile = [&](double q) {
    double cumulative = 0;
    for (const auto& [seconds, p] : outcomes) {
      cumulative += p;
      if (cumulative >= q - 1e-12) return seconds;
    }
    return outcomes.back().first;
  };
  left.median = quantile(0.5);
  left.p90 = quantile(0.9);
  for (const auto& [seconds, p] : outcomes) left.expected_error += p * std::abs(seconds - left.median);
  return left;
}

double ExpectedSecondsLeft(const TimeModel& model, const std::vector<LegAhead>& ahead,
                           bool return_home) {
  return SecondsLeftDistribution(model, ahead, return_home).mean;
}

}  // namespace losae::search
