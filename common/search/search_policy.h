// The search policy of an episode, shared by the orchestrator (which observes a stop with the
// robot) and the offline evaluator (which observes it with a detector model): the belief over the
// stops, the next stop, what a stop searched in vain does to the belief, re-planning, the give-up
// rule, the bound on stops and the second pass with side views. Pure: no gRPC, no proto, no clock.
#ifndef LOSAE_COMMON_SEARCH_SEARCH_POLICY_H_
#define LOSAE_COMMON_SEARCH_SEARCH_POLICY_H_

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace losae::search {

// A remembered object and p(target | it) (one instance's share of its label's probability).
struct Candidate {
  std::string label;
  std::string waypoint_id;
  double probability = 0;
};

// What the policy asks its planner: an order over the stops holding these objects, from `start`.
struct PlanInput {
  std::string start_waypoint_id;
  std::vector<Candidate> objects;
};

// A stop of a plan with the objective's own belief in it (normalised s(w) for every objective but
// room_search, whose belief comes from its room probabilities).
struct OrderedStop {
  std::string waypoint_id;
  double score = 0;
};

// The planning service, or the planner in process; the objective and solver are the planner's.
class StopPlanner {
 public:
  virtual ~StopPlanner() = default;
  virtual absl::StatusOr<std::vector<OrderedStop>> Plan(const PlanInput& input) = 0;
};

enum class SideViews { kSecondPass, kEveryStop, kNever };
// "second_pass" | "every_stop" | "never"; INVALID_ARGUMENT naming the choices otherwise.
absl::StatusOr<SideViews> ParseSideViews(const std::string& name);

struct SearchConfig {
  // Give up once the stops searched hold this much of the belief.
  double stop_mass = 0.95;
  // Re-plan from where the robot stands after every stop searched in vain.
  bool replan = false;
  // The detector misses a target in view with this probability: a stop searched in vain keeps this
  // share of its belief.
  double miss_rate = 0.1;
  // Whether a re-plan may send the robot back to a stop it searched (objectives that weigh each
  // stop by its probability; those that visit every planned stop would walk back and forth).
  bool revisit_searched = false;
  SideViews side_views = SideViews::kSecondPass;
  // Episodes end after this many stops per stop of the first plan (plus one).
  int max_stops_per_stop = 4;

  absl::Status Validate() const;
};

// Where the robot goes next and how it looks there.
struct Visit {
  std::string waypoint_id;
  int index = 0;              // 1-based, over the whole episode
  double probability = 0;     // the stop's first belief
  bool from_waypoint = true;  // look at the remembered objects from the waypoint
  bool side_views = false;    // and from beside them
  bool second_pass = false;
};

// A stop the search will still visit, with the chance that the target is there given that it has
// not been found yet (the detector's misses taken into account).
struct StopAhead {
  std::string waypoint_id;
  double probability = 0;
};

enum class Ending {
  kSearching,
  kGaveUp,     // the stops searched hold stop_mass of the belief
  kExhausted,  // every planned stop was searched
  kStopLimit,  // max_stops_per_stop reached
};

class SearchPolicy {
 public:
  // `planner` is not owned and must outlive the policy.
  SearchPolicy(SearchConfig config, std::vector<Candidate> candidates, StopPlanner* planner);

  // The first plan, from the robot's waypoint. FAILED_PRECONDITION when nothing can be searched;
  // the planner's error otherwise.
  absl::Status Begin(const std::string& start_waypoint_id);

  // The next stop, or nullopt once the search is over (ending() says why). May plan the second
  // pass, from `here` (where the robot stands).
  absl::StatusOr<std::optional<Visit>> Next(const std::string& here);

  // The robot searched the stop and did not see the target: the belief is updated and, with
  // replan, the rest planned again from there.
  // A stop the robot could not reach needs no call: it stays unsearched.
  absl::Status SearchedInVain(const Visit& visit);

  // The stops this pass will still visit, in order, up to the one at which the give-up rule would
  // end it: first the one Next() returned last, while `current_unsearched` (the robot walks to it
  // or looks there). Empty once the search is over.
  std::vector<StopAhead> Ahead(bool current_unsearched) const;

  Ending ending() const { return ending_; }
  // Share of the (current pass's) belief in the stops searched.
  double progress() const { return progress_; }
  int stops_visited() const { return stops_visited_; }
  int stop_count() const { return static_cast<int>(first_belief_.size()); }
  int max_stops() const { return max_stops_; }
  bool in_second_pass() const { return second_pass_; }
  const std::vector<OrderedStop>& plan() const { return plan_; }
  // waypoint → its first belief (the give-up rule's measure).
  const std::map<std::string, double>& first_belief() const { return first_belief_; }

 private:
  absl::Status PlanFrom(const std::string& here, const std::map<std::string, double>& belief);
  bool GivenUp() const { return progress_ >= config_.stop_mass - 1e-12; }

  SearchConfig config_;
  std::vector<Candidate> candidates_;
  StopPlanner* planner_;
  std::map<std::string, double> candidate_mass_;  // waypoint → Σ candidate probability
  std::map<std::string, double> first_belief_;
  std::map<std::string, double> pass_mass_;  // the give-up measure of the current pass
  std::map<std::string, double> belief_;
  std::vector<OrderedStop> plan_;
  size_t next_ = 0;
  std::set<std::string> searched_;  // in this pass
  double progress_ = 0;
  int stops_visited_ = 0;
  int max_stops_ = 0;
  bool second_pass_ = false;
  bool second_pass_left_ = false;
  Ending ending_ = Ending::kSearching;
};

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_SEARCH_POLICY_H_
