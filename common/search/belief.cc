#include "common/search/belief.h"

#include <algorithm>
#include <cmath>

namespace losae::search {
namespace {

double Lookup(const std::map<std::string, double>& by_label, const std::string& label) {
  auto it = by_label.find(label);
  return it == by_label.end() ? 0.0 : it->second;
}

}  // namespace

std::vector<std::string> DistinctLabels(const std::vector<Remembered>& objects) {
  std::vector<std::string> labels;
  std::map<std::string, int> seen;
  for (const Remembered& o : objects) {
    if (seen[o.label]++ == 0) labels.push_back(o.label);
  }
  return labels;
}

std::vector<Candidate> ShareByInstance(const std::vector<Remembered>& objects,
                                       const std::map<std::string, double>& label_probability,
                                       double scale) {
  std::map<std::string, int> instances_of;
  for (const Remembered& o : objects) ++instances_of[o.label];
  std::vector<Candidate> candidates;
  for (const Remembered& o : objects) {
    candidates.push_back(
        {o.label, o.waypoint_id, scale * Lookup(label_probability, o.label) / instances_of[o.label]});
  }
  return candidates;
}

absl::Status MemoryTrust::Validate() const {
  if (!(half_life_hours > 0)) return absl::InvalidArgumentError("half_life_hours must be > 0");
  if (!(kept_per_miss >= 0 && kept_per_miss <= 1))
    return absl::InvalidArgumentError("kept_per_miss must be in [0, 1]");
  return absl::OkStatus();
}

double TrustOf(const MemoryTrust& trust, double hours_since_seen, int misses) {
  return std::exp2(-std::max(0.0, hours_since_seen) / trust.half_life_hours) *
         std::pow(trust.kept_per_miss, std::max(0, misses));
}

double WeighByTrust(const std::vector<double>& trust, std::vector<Candidate>* candidates) {
  double before = 0, after = 0;
  for (size_t i = 0; i < candidates->size(); ++i) {
    Candidate& c = (*candidates)[i];
    before += c.probability;
    if (i < trust.size()) c.probability *= std::clamp(trust[i], 0.0, 1.0);
    after += c.probability;
  }
  return before > 0 ? std::clamp(1 - after / before, 0.0, 1.0) : 0.0;
}

std::map<std::string, int> ObjectsAt(const std::vector<Remembered>& objects) {
  std::map<std::string, int> at;
  for (const Remembered& o : objects) ++at[o.waypoint_id];
  return at;
}

std::vector<Candidate> BuildBelief(BeliefSource source, const std::vector<Remembered>& objects,
                                   const std::map<std::string, double>& label_probability,
                                   const std::string& target_label,
                                   const std::string& target_waypoint) {
  if (source == BeliefSource::kReasoning) return ShareByInstance(objects, label_probability);
  const std::map<std::string, int> objects_at = ObjectsAt(objects);
  std::vector<Candidate> candidates;
  for (const Remembered& o : objects) {
    const double share =
        source == BeliefSource::kUniform
            ? 1.0 / static_cast<double>(objects_at.size() * objects_at.at(o.waypoint_id))
            : (o.waypoint_id == target_waypoint ? 1.0 : 0.0);
    candidates.push_back({o.label, o.waypoint_id, share});
  }
  if (source == BeliefSource::kOracle && !objects_at.count(target_waypoint))
    candidates.push_back({target_label, target_waypoint, 1.0});
  return candidates;
}

std::map<std::string, double> BestSimilarityByWaypoint(
    const std::vector<Remembered>& objects, const std::map<std::string, double>& similarity) {
  std::map<std::string, double> best;
  for (const Remembered& o : objects) {
    double& b = best[o.waypoint_id];
    b = std::max(b, Lookup(similarity, o.label));
  }
  return best;
}

std::map<std::string, double> WaypointShares(const std::vector<Candidate>& candidates) {
  std::map<std::string, double> shares;
  double total = 0;
  for (const Candidate& c : candidates) {
    if (!(c.probability > 0)) continue;
    shares[c.waypoint_id] += c.probability;
    total += c.probability;
  }
  if (!(total > 0)) return {};
  for (auto& [w, p] : shares) p /= total;
  return shares;
}

}  // namespace losae::search
