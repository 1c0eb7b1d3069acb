// The belief a search starts from: p(target | each remembered object) from reasoning's label
// probabilities, or one of the two references that share the default's planner and give-up rule
// (uniform: every stop equally likely; oracle: all mass on the target's waypoint), and Room
// Search's similarity per waypoint. Written once for the orchestrator and the offline walk. Pure.
#ifndef LOSAE_COMMON_SEARCH_BELIEF_H_
#define LOSAE_COMMON_SEARCH_BELIEF_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "common/search/search_policy.h"

namespace losae::search {

// What a method believes before the search (a method trait).
enum class BeliefSource { kReasoning, kUniform, kOracle };

// A remembered object, as the belief sees it.
struct Remembered {
  std::string label;
  std::string waypoint_id;
};

// The distinct labels, in the order first remembered.
std::vector<std::string> DistinctLabels(const std::vector<Remembered>& objects);

// Each object's p(target | it): its label's probability (0 when reasoning gave none) split evenly
// among the label's instances, times `scale` (what is left after other evidence, such as where
// the target was last found). One candidate per object, in order.
std::vector<Candidate> ShareByInstance(const std::vector<Remembered>& objects,
                                       const std::map<std::string, double>& label_probability,
                                       double scale = 1.0);

// The belief of `source`: ShareByInstance for kReasoning; kUniform gives every stop the same
// share, split among its objects; kOracle puts all mass on `target_waypoint` (a candidate of its
// own, labelled `target_label`, when nothing was remembered there).
std::vector<Candidate> BuildBelief(BeliefSource source, const std::vector<Remembered>& objects,
                                   const std::map<std::string, double>& label_probability,
                                   const std::string& target_label,
                                   const std::string& target_waypoint);

// How far the search trusts that a remembered object is still where it was seen, as a neighbour:
// halved for each `half_life_hours` since it was last seen (things on a farm are moved; the memory
// of one not looked at for a week is a guess), and times `kept_per_miss` for each stop in a row
// whose looks should have shown it and did not (with the detector's miss rate of a tenth, one miss
// leaves about even odds that it is still there). A prior: the evaluation's simulated days pass
// in seconds, so no figure of it was fitted to a trial (README).
struct MemoryTrust {
  double half_life_hours = 168;
  double kept_per_miss = 0.5;

  absl::Status Validate() const;
};
double TrustOf(const MemoryTrust& trust, double hours_since_seen, int misses);

// Each candidate's probability times its trust. Returns the share of the total that was taken
// off: the chance the target's neighbour is no longer where it was remembered, and the target
// with it (the search gives it to the places nothing remembered points at).
double WeighByTrust(const std::vector<double>& trust, std::vector<Candidate>* candidates);

// Each waypoint's share of the candidates' probability (normalised; empty when none is positive).
std::map<std::string, double> WaypointShares(const std::vector<Candidate>& candidates);

// The objects looked at at each stop.
std::map<std::string, int> ObjectsAt(const std::vector<Remembered>& objects);

// Room Search's order within a room: each waypoint's most similar remembered label (0 when
// reasoning gave no similarity).
std::map<std::string, double> BestSimilarityByWaypoint(
    const std::vector<Remembered>& objects, const std::map<std::string, double>& similarity);

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_BELIEF_H_
