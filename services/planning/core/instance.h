// The abstract search problem the solvers work on: n stops with scores, the distance from the start
// to each stop and between stops, and an objective that prices each leg of a visit order.
#ifndef LOSAE_SERVICES_PLANNING_CORE_INSTANCE_H_
#define LOSAE_SERVICES_PLANNING_CORE_INSTANCE_H_

#include <vector>

#include "absl/strings/string_view.h"

namespace losae::planning {

struct Instance {
  int n = 0;
  // Normalised stop scores (they sum to 1).
  std::vector<double> score;
  // Distance from the start to stop i.
  std::vector<double> start_distance;
  // dist[i * n + j]: distance from stop i to stop j (may be asymmetric, e.g. between rooms).
  std::vector<double> dist;

  double Distance(int from, int to) const {
    return dist[static_cast<size_t>(from) * static_cast<size_t>(n) + static_cast<size_t>(to)];
  }
};

// An objective whose cost is a sum over the legs of the route. A leg of length d reaching a stop
// costs distance_weight · d + constant, both from the stop's score and the prefix before it (how
// many stops, how much probability). The paper's eq. 3 and the expected search distance both have
// this form, which is what makes the subset DP exact: the prefix enters only through the visited
// set.
struct LegTerms {
  double distance_weight;
  double constant;
};

class RouteObjective {
 public:
  virtual ~RouteObjective() = default;
  virtual absl::string_view name() const = 0;
  // prefix_count stops holding prefix_mass probability were visited before this leg.
  virtual LegTerms Terms(double stop_score, int prefix_count, double prefix_mass) const = 0;

  double LegCost(double distance, double stop_score, int prefix_count, double prefix_mass) const {
    const LegTerms terms = Terms(stop_score, prefix_count, prefix_mass);
    return terms.distance_weight * distance + terms.constant;
  }
};

// Paper eq. 3: C = Σ d(w_{i-1}, w_i) − λ Σ s(w_i) / i, stops indexed from 1, w_0 the start.
class LosaeObjective final : public RouteObjective {
 public:
  explicit LosaeObjective(double score_weight) : score_weight_(score_weight) {}
  absl::string_view name() const override { return "losae"; }
  LegTerms Terms(double stop_score, int prefix_count, double prefix_mass) const override {
    return {1.0, -score_weight_ * stop_score / static_cast<double>(prefix_count + 1)};
  }

 private:
  double score_weight_;
};

// Σ_k P(stop k) · (distance walked until stop k) = Σ_legs length · P(not found before the leg).
class ExpectedDistanceObjective final : public RouteObjective {
 public:
  absl::string_view name() const override { return "expected_distance"; }
  LegTerms Terms(double stop_score, int prefix_count, double prefix_mass) const override {
    const double remaining = 1.0 - prefix_mass;
    return {remaining > 0 ? remaining : 0.0, 0.0};
  }
};

// Σ_k P(found at stop k) · (time until stop k's scan ends), on an instance whose legs are seconds
// (TimedInstance): a leg is paid while the target is not yet found, and a visit to a stop holding
// it finds it with probability 1 − miss_rate.
class ExpectedTimeObjective final : public RouteObjective {
 public:
  explicit ExpectedTimeObjective(double miss_rate) : detect_rate_(1.0 - miss_rate) {}
  absl::string_view name() const override { return "expected_time"; }
  LegTerms Terms(double stop_score, int prefix_count, double prefix_mass) const override {
    const double remaining = 1.0 - detect_rate_ * prefix_mass;
    return {remaining > 0 ? remaining : 0.0, 0.0};
  }

 private:
  double detect_rate_;
};

// The instance in seconds: a leg to stop j takes its distance / speed plus j's scan.
Instance TimedInstance(const Instance& distances, const std::vector<double>& scan_seconds,
                       double speed_mps);

// The cost of visiting the stops in `order` (each stop once; a prefix of all stops is allowed).
double EvaluateOrder(const Instance& instance, const RouteObjective& objective,
                     const std::vector<int>& order);

}  // namespace losae::planning

#endif  // LOSAE_SERVICES_PLANNING_CORE_INSTANCE_H_
