// The search policy of an episode, shared by the orchestrator (which observes a stop with the
// robot) and the offline evaluator (which observes it with a detector model): the belief over the
// stops, the next stop, what a stop searched in vain does to the belief, re-planning, the give-up
// rule, the bound on stops and the second pass with side views. Pure: no gRPC, no proto, no clock.
#ifndef LOSAE_COMMON_SEARCH_SEARCH_POLICY_H_
#define LOSAE_COMMON_SEARCH_SEARCH_POLICY_H_

#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/search/look_plan.h"
#include "common/search/time_left.h"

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

// When a stop is also looked at from beside its remembered objects:
// - kSecondPass: only in a second pass over the stops searched in vain, once the first is over;
// - kWhenWorthIt: as kSecondPass, but a first-pass stop gets them at once (after its waypoint's
//   looks missed) when they are worth their time (SearchPolicy::set_costs), and no second look;
// - kEveryStop: at every stop, after its waypoint's looks;
// - kNever.
enum class SideViews { kSecondPass, kWhenWorthIt, kEveryStop, kNever };
// The names, for messages and flags: "second_pass, when_worth_it, every_stop, never".
extern const char kSideViewsChoices[];
// "second_pass" | "when_worth_it" | "every_stop" | "never"; INVALID_ARGUMENT naming the choices
// otherwise.
absl::StatusOr<SideViews> ParseSideViews(const std::string& name);

// Which places a search must have searched before it may end NOT_FOUND.
enum class Coverage {
  kEveryWaypoint,     // every waypoint of the map (those without remembered objects last)
  kRememberedPlaces,  // the waypoints with remembered objects
};
// "every_waypoint" | "remembered_places"; INVALID_ARGUMENT naming them otherwise.
absl::StatusOr<Coverage> ParseCoverage(const std::string& name);

struct SearchConfig {
  // Give up once the stops searched hold this much of the belief. Below 1 it is a budget the
  // request (or an evaluation's ablation) sets: the search may end NOT_FOUND with places never
  // searched. 1, the default: the search ends only once `coverage` is complete.
  double stop_mass = 1.0;
  // Under full coverage, the first pass follows the plan until its stops hold this much of the
  // belief; what is left (the plan's last stops, the side views of the stops searched in vain and
  // the places with nothing remembered) is then visited in the order of its expected gain per
  // second, each once.
  double planned_mass = 0.95;
  Coverage coverage = Coverage::kEveryWaypoint;
  // The chance that the target lies by no remembered object (moved, or its neighbour moved),
  // spread evenly over the map's waypoints: what orders a look around where nothing is
  // remembered against the other places left. A prior, not fitted to any trial.
  double unremembered_mass = 0.1;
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

// What the policy weighs looking from beside a stop's objects right after the waypoint's looks
// missed against coming back for them in the second pass: the time model, the walk between two
// stops, the objects remembered at each and the side views' geometry (SearchSpec::Costs).
struct SearchCosts {
  TimeModel time;
  std::function<double(const std::string& from, const std::string& to)> distance_m;
  std::map<std::string, int> objects_at;
  LookGeometry looks;
  // Per waypoint, its remembered objects with what each hides from the waypoint's looks
  // (StopObjects). A stop without them is weighed whole, at the detector's miss rate.
  std::map<std::string, std::vector<StopObject>> stop_objects;

  double WalkSeconds(const std::string& from, const std::string& to) const;
  // The waypoint's looks at its objects.
  double ScanSeconds(const std::string& waypoint) const;
  // The walk to each object's two viewpoints and a look from each.
  double SideViewSeconds(const std::string& waypoint) const;
  int ObjectsAt(const std::string& waypoint) const;
  // The chance that the waypoint's looks miss a target there: the detector's miss rate, or the
  // target hidden behind or under what is remembered there (weighed by each object's probability).
  double MissAt(const std::string& waypoint, double miss_rate) const;
  // The side views of this many objects.
  double SideViewSeconds(int objects) const;
};

// Where the robot goes next and how it looks there.
struct Visit {
  std::string waypoint_id;
  int index = 0;              // 1-based, over the whole episode
  double probability = 0;     // the stop's first belief
  bool from_waypoint = true;  // look at the remembered objects from the waypoint
  // and (after those looks, if they missed) from beside them: all of them, or only those of
  // these labels (a first visit's side views where they are worth it)
  bool side_views = false;
  std::vector<std::string> side_view_labels;
  // and all round (a place with nothing remembered)
  bool look_around = false;
  bool second_pass = false;
  // Visited in the coverage tail (after the plan's first pass).
  bool coverage_tail = false;
};

// A visit's looks in the time model's units: the fixed part of a scan (0 or 1), the looks counted
// in objects' scans (each scan_seconds_per_object), and the metres walked between viewpoints.
struct LookWork {
  double stops = 0;
  double object_looks = 0;
  double walk_m = 0;
};
LookWork VisitWork(const SearchCosts& costs, const Visit& visit);
double WorkSeconds(const TimeModel& time, const LookWork& work);

// The seconds of a visit's looks under the costs' time model (the walk to it excluded).
double VisitSeconds(const SearchCosts& costs, const Visit& visit);

// A stop the search will still visit, with the chance that the target is there given that it has
// not been found yet (the detector's misses taken into account).
struct StopAhead {
  std::string waypoint_id;
  double probability = 0;
  // What its looks take under the policy's costs (VisitSeconds): a scan, side views, a look round.
  double look_seconds = 0;
};

enum class Ending {
  kSearching,
  kGaveUp,            // the stops searched hold stop_mass (below 1) of the belief
  kExhausted,         // every planned stop was searched (stop_mass below 1)
  kStopLimit,         // max_stops_per_stop reached (stop_mass below 1; covering, the planned
                      // pass ends there and the coverage tail follows)
  kCoverageComplete,  // every place the coverage asks for was searched (or could not be reached)
  kBudget,            // the request's distance or time budget was spent (EndOnBudget)
};
// "coverage complete", "budget", ...: for messages and the episode's end_reason.
const char* EndingName(Ending ending);

class SearchPolicy {
 public:
  // `planner` is not owned and must outlive the policy.
  SearchPolicy(SearchConfig config, std::vector<Candidate> candidates, StopPlanner* planner);

  // Under SideViews::kWhenWorthIt, a first-pass stop gets side views at once when the chance that
  // the target is there although the waypoint's looks missed it, times the time until the search
  // would be back (covering: when its coverage tail, in its own order, would come back to them),
  // exceeds what they cost when it is not: object by object when the costs know
  // the stop's objects (SearchCosts::stop_objects: each one's probability and what it hides), the
  // stop as a whole otherwise. Such a stop is left out of the
  // second pass. Without costs they wait for the second pass.
  void set_costs(SearchCosts costs) { costs_ = std::move(costs); }
  // Every waypoint of the map: under Coverage::kEveryWaypoint, those without a remembered object
  // are looked around once before the search may end. Call before Begin().
  void set_map_waypoints(std::vector<std::string> waypoints) {
    map_waypoints_ = std::move(waypoints);
  }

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
  // The stop's looks missed remembered objects that held `share` (0..1) of the stop's belief:
  // they were moved or taken away, and a target beside them is wherever they are now, not here.
  // Under Coverage::kEveryWaypoint that share of the stop's mass goes to the look rounds of the
  // places not looked round yet, and once the planned stops left hold less than those, the
  // planned pass ends and the coverage tail (best gain per second first) takes the rest. Call it
  // before SearchedInVain for the same visit.
  void NeighboursMissing(const std::string& waypoint_id, double share);

  // The stops this pass will still visit, in order, up to the one at which the give-up rule would
  // end it: first the one Next() returned last, while `current_unsearched` (the robot walks to it
  // or looks there). Empty once the search is over.
  std::vector<StopAhead> Ahead(bool current_unsearched) const;

  // The caller's budget (distance, time) is spent: the search ends with Ending::kBudget.
  void EndOnBudget() { ending_ = Ending::kBudget; }

  // The places the search has not searched (yet): the remembered stops never looked at and,
  // under Coverage::kEveryWaypoint, the waypoints never looked around. In map order.
  std::vector<std::string> Unsearched() const;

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
  // Whether the search ends only on coverage (stop_mass 1) rather than on a give-up mass.
  bool Covering() const { return config_.stop_mass >= 1 - 1e-12; }
  // Where the current pass ends: the give-up mass, or (covering) where the coverage tail begins.
  double PassEndMass() const { return Covering() ? config_.planned_mass : config_.stop_mass; }
  bool GivenUp() const { return progress_ >= PassEndMass() - 1e-12; }

  // The coverage tail: each place left, once, best expected gain per second first.
  enum class TailKind { kFirstLook, kSideViews, kLookAround };
  struct TailItem {
    std::string waypoint_id;
    TailKind kind = TailKind::kFirstLook;
  };
  bool SideViewsLater() const {
    return config_.side_views == SideViews::kSecondPass ||
           config_.side_views == SideViews::kWhenWorthIt;
  }
  // The tail's items once the first pass has searched `searched` (side-viewing `side_viewed`).
  std::vector<TailItem> TailItems(const std::set<std::string>& searched,
                                  const std::set<std::string>& side_viewed) const;
  double TailSeconds(const std::string& from, const TailItem& item) const;
  // How the items of one visit (all at one waypoint) are visited, without index and probability.
  Visit TailVisit(const std::vector<TailItem>& group) const;
  // Removes items[index] and every other item at its waypoint: the robot, standing there, does
  // them in one visit.
  static std::vector<TailItem> TakeAt(std::vector<TailItem>* items, size_t index);
  // After a group searched in vain, what it leaves (a first look leaves side views).
  void AddFollowUps(const std::vector<TailItem>& group, std::vector<TailItem>* items) const;
  // The chance of the target being at each place given it has not been found yet
  // (unnormalised): by the remembered objects of a stop, (1 − unremembered_mass)·s(w); anywhere
  // round a waypoint, its share of unremembered_mass. Each search in vain multiplies by the miss
  // rate.
  struct PlaceMass {
    std::map<std::string, double> at, around;
    double& Of(const TailItem& item) {
      return (item.kind == TailKind::kLookAround ? around : at)[item.waypoint_id];
    }
    double Get(const TailItem& item) const;
    double Total() const;
  };
  // The index of the item with the best mass per second from `from`; nullopt for none.
  std::optional<size_t> BestTailItem(const std::string& from, const std::vector<TailItem>& items,
                                     const PlaceMass& mass) const;
  // The tail's visits in the order they would come from `from` if nothing is found, each with
  // its unnormalised mass when visited; `mass` is updated as the simulated visits miss.
  std::vector<StopAhead> TailOrder(std::string from, std::vector<TailItem> items,
                                   PlaceMass* mass) const;
  // Σ of the group's mass before the visit; each multiplied by the miss rate.
  double VisitInVain(const std::vector<TailItem>& group, PlaceMass* mass) const;
  absl::StatusOr<std::optional<Visit>> NextInTail(const std::string& here);
  double TotalMass() const;
  const SearchCosts& CostsOrDefault() const;
  // The chance of each stop holding the target given it has not been found yet (unnormalised,
  // with the total).
  double Weight(const std::string& waypoint) const;
  double TotalWeight() const;
  // Under kWhenWorthIt, whether a first-pass stop gets side views at once: nullopt, none; empty,
  // of every object; else of the objects of those labels (each weighed on its own when the costs
  // know the stop's objects).
  std::optional<std::vector<std::string>> SideViewsWorthNow(size_t plan_index) const;
  // If plan_[plan_index]'s looks from the waypoint miss and nothing is found after, the seconds
  // until the search is back there to look from beside its objects.
  double SecondsUntilBack(size_t plan_index) const;
  // The stops of the plan from `from_index` on that this pass will visit (not searched unless it
  // re-plans, each once, none of `listed`), up to the one at which the stops searched would hold
  // the pass's end mass (PassEndMass), counting from `mass`.
  std::vector<std::string> StopsThroughGiveUp(size_t from_index, double mass,
                                              std::set<std::string> listed) const;
  double PassMass(const std::string& waypoint) const;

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
  std::set<std::string> side_viewed_;  // in the first pass
  std::optional<SearchCosts> costs_;
  double progress_ = 0;
  int stops_visited_ = 0;
  int max_stops_ = 0;
  bool second_pass_ = false;
  bool second_pass_left_ = false;
  Ending ending_ = Ending::kSearching;
  // Coverage: every map waypoint, and where the target may still be.
  std::vector<std::string> map_waypoints_;
  PlaceMass mass_;
  std::set<std::string> searched_ever_;   // looked at from the waypoint (remembered stops)
  std::set<std::string> looked_around_;
  bool in_tail_ = false;
  // NeighboursMissing moved more to the look rounds than the planned stops left hold: the planned
  // pass ends at the next stop searched in vain.
  bool neighbours_left_ = false;
  std::vector<TailItem> tail_;
  std::vector<TailItem> current_tail_group_;  // the tail's last Next()
  std::string last_from_;                      // where the last Next() was asked from
};

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_SEARCH_POLICY_H_
