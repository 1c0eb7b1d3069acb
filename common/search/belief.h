// The belief a search starts from: p(target | each remembered object) from reasoning's label
// probabilities, or one of the two references that share the default's planner and give-up rule
// (uniform: every stop equally likely; oracle: all mass on the target's waypoint), and Room
// Search's similarity per waypoint. Written once for the orchestrator and the offline walk. Pure.
#ifndef LOSAE_COMMON_SEARCH_BELIEF_H_
#define LOSAE_COMMON_SEARCH_BELIEF_H_

#include <map>
#include <string>
#include <vector>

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
