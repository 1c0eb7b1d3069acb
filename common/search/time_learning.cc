#include "common/search/time_learning.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"

namespace losae::search {
namespace {

// A default walk, for weighing the default speed against the walks seen.
constexpr double kPriorWalkM = 10.0;

// The fields by name, for Encode/Decode.
std::vector<std::pair<const char*, double*>> Fields(TimeObservations& o, double* walks,
                                                    double* scans, double* finds) {
  return {{"walks", walks},           {"walk_m", &o.walk_m},          {"walk_s", &o.walk_s},
          {"scans", scans},           {"stops_stops", &o.stops_stops}, {"stops_looks", &o.stops_looks},
          {"looks_looks", &o.looks_looks}, {"stops_y", &o.stops_y},   {"looks_y", &o.looks_y},
          {"finds", finds},           {"find_s", &o.find_s}};
}

}  // namespace

void TimeObservations::AddWalk(double map_m, double seconds) {
  if (!(map_m >= 1.0) || !(seconds > 0) || !std::isfinite(map_m) || !std::isfinite(seconds))
    return;
  ++walks;
  walk_m += map_m;
  walk_s += seconds;
}

void TimeObservations::AddScan(const LookWork& work, double seconds, double walk_speed_mps) {
  if (!std::isfinite(seconds) || seconds < 0 || !(walk_speed_mps > 0)) return;
  if (work.stops <= 0 && work.object_looks <= 0) return;
  const double y = std::max(0.0, seconds - work.walk_m / walk_speed_mps);
  ++scans;
  stops_stops += work.stops * work.stops;
  stops_looks += work.stops * work.object_looks;
  looks_looks += work.object_looks * work.object_looks;
  stops_y += work.stops * y;
  looks_y += work.object_looks * y;
}

void TimeObservations::AddFind(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return;
  ++finds;
  find_s += seconds;
}

void TimeObservations::Merge(const TimeObservations& other) {
  walks += other.walks;
  walk_m += other.walk_m;
  walk_s += other.walk_s;
  scans += other.scans;
  stops_stops += other.stops_stops;
  stops_looks += other.stops_looks;
  looks_looks += other.looks_looks;
  stops_y += other.stops_y;
  looks_y += other.looks_y;
  finds += other.finds;
  find_s += other.find_s;
  if (walks > kMaxRemembered) {
    const double keep = static_cast<double>(kMaxRemembered) / walks;
    walk_m *= keep;
    walk_s *= keep;
    walks = kMaxRemembered;
  }
  if (scans > kMaxRemembered) {
    const double keep = static_cast<double>(kMaxRemembered) / scans;
    for (double* sum : {&stops_stops, &stops_looks, &looks_looks, &stops_y, &looks_y}) *sum *= keep;
    scans = kMaxRemembered;
  }
  if (finds > kMaxRemembered) {
    find_s *= static_cast<double>(kMaxRemembered) / finds;
    finds = kMaxRemembered;
  }
}

std::string TimeObservations::Encode() const {
  TimeObservations copy = *this;
  double w = walks, s = scans, f = finds;
  std::string out;
  for (const auto& [name, value] : Fields(copy, &w, &s, &f))
    absl::StrAppend(&out, out.empty() ? "" : " ", name, "=", absl::StrFormat("%.17g", *value));
  return out;
}

absl::StatusOr<TimeObservations> TimeObservations::Decode(absl::string_view text) {
  TimeObservations o;
  double w = 0, s = 0, f = 0;
  std::map<std::string, double*> fields;
  for (const auto& [name, value] : Fields(o, &w, &s, &f)) fields[name] = value;
  for (absl::string_view item : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    std::pair<std::string, std::string> kv = absl::StrSplit(item, absl::MaxSplits('=', 1));
    auto it = fields.find(kv.first);
    double value = 0;
    if (it == fields.end() || !absl::SimpleAtod(kv.second, &value) || !std::isfinite(value) ||
        value < -1e12 || value > 1e12) {
      return absl::DataLossError(absl::StrCat("time observations: cannot read \"", item, "\""));
    }
    *it->second = value;
  }
  if (w < 0 || s < 0 || f < 0) return absl::DataLossError("time observations: negative count");
  o.walks = static_cast<int>(w);
  o.scans = static_cast<int>(s);
  o.finds = static_cast<int>(f);
  return o;
}

TimeModel LearnedTimeModel(const TimeModel& defaults, const TimeObservations& seen,
                           double prior_weight) {
  TimeModel model = defaults;
  const double w = std::max(0.0, prior_weight);
  if (seen.walks > 0 && seen.walk_s > 0) {
    const double prior_m = w * kPriorWalkM;
    model.walk_speed_mps =
        (prior_m + seen.walk_m) / (prior_m / defaults.walk_speed_mps + seen.walk_s);
  }
  if (seen.scans > 0) {
    // Ridge towards the defaults: (XᵀX + w·I) θ = Xᵀy + w·θ₀.
    const double a = seen.stops_stops + w, b = seen.stops_looks, d = seen.looks_looks + w;
    const double r1 = seen.stops_y + w * defaults.scan_seconds_per_stop;
    const double r2 = seen.looks_y + w * defaults.scan_seconds_per_object;
    const double det = a * d - b * b;
    if (std::abs(det) > 1e-12) {
      model.scan_seconds_per_stop = std::max(0.0, (d * r1 - b * r2) / det);
      model.scan_seconds_per_object = std::max(0.0, (a * r2 - b * r1) / det);
    }
  }
  if (seen.finds > 0) {
    model.find_seconds = (w * defaults.find_seconds + seen.find_s) / (w + seen.finds);
  }
  return model;
}

EtaCorrection FitEtaCorrection(const std::vector<EtaRecord>& records, int min_episodes) {
  std::vector<double> median_ratio, p90_ratio;
  for (const EtaRecord& r : records) {
    if (!(r.median_s > 0) || !(r.p90_s > 0) || !(r.actual_s > 0) || !std::isfinite(r.median_s) ||
        !std::isfinite(r.p90_s) || !std::isfinite(r.actual_s)) {
      continue;
    }
    median_ratio.push_back(r.actual_s / r.median_s);
    p90_ratio.push_back(r.actual_s / r.median_s);
  }
  EtaCorrection correction;
  const size_t n = median_ratio.size();
  if (n == 0 || n < static_cast<size_t>(std::max(1, min_episodes))) return correction;
  std::sort(median_ratio.begin(), median_ratio.end());
  std::sort(p90_ratio.begin(), p90_ratio.end());
  correction.median_factor =
      n % 2 == 1 ? median_ratio[n / 2] : 0.5 * (median_ratio[n / 2 - 1] + median_ratio[n / 2]);
  const size_t rank = static_cast<size_t>(std::ceil(0.9 * static_cast<double>(n + 1)));
  correction.p90_factor = p90_ratio[std::min(n, rank) - 1];
  correction.episodes = static_cast<int>(n);
  return correction;
}

}  // namespace losae::search
