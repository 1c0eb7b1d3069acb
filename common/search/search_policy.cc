#include "common/search/search_policy.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace losae::search {

const char kSideViewsChoices[] = "second_pass, when_worth_it, every_stop, never";

absl::StatusOr<SideViews> ParseSideViews(const std::string& name) {
  if (name == "second_pass") return SideViews::kSecondPass;
  if (name == "when_worth_it") return SideViews::kWhenWorthIt;
  if (name == "every_stop") return SideViews::kEveryStop;
  if (name == "never") return SideViews::kNever;
  return absl::InvalidArgumentError(
      absl::StrCat("side_views must be one of ", kSideViewsChoices, ", not \"", name, "\""));
}

absl::Status SearchConfig::Validate() const {
  if (!(stop_mass > 0 && stop_mass <= 1))
    return absl::InvalidArgumentError("stop_mass must be in (0, 1]");
  if (!(miss_rate >= 0 && miss_rate < 1))
    return absl::InvalidArgumentError("miss_rate must be in [0, 1)");
  if (max_stops_per_stop < 1) return absl::InvalidArgumentError("max_stops_per_stop must be >= 1");
  return absl::OkStatus();
}

double SearchCosts::WalkSeconds(const std::string& from, const std::string& to) const {
  return distance_m ? distance_m(from, to) / time.walk_speed_mps : 0.0;
}

int SearchCosts::ObjectsAt(const std::string& waypoint) const {
  auto it = objects_at.find(waypoint);
  return it == objects_at.end() ? 0 : it->second;
}

double SearchCosts::ScanSeconds(const std::string& waypoint) const {
  return search::ScanSeconds(time, ObjectsAt(waypoint));
}

double SearchCosts::SideViewSeconds(const std::string& waypoint) const {
  return search::SideViewSeconds(time, looks, ObjectsAt(waypoint));
}

SearchPolicy::SearchPolicy(SearchConfig config, std::vector<Candidate> candidates,
                           StopPlanner* planner)
    : config_(std::move(config)), candidates_(std::move(candidates)), planner_(planner) {
  for (const Candidate& c : candidates_) candidate_mass_[c.waypoint_id] += c.probability;
}

absl::Status SearchPolicy::Begin(const std::string& start_waypoint_id) {
  double total = 0;
  for (const auto& [waypoint, mass] : candidate_mass_) total += mass;
  if (!(total > 0)) {
    return absl::FailedPreconditionError(
        "no remembered object has a positive probability: nothing to search");
  }
  absl::StatusOr<std::vector<OrderedStop>> plan = planner_->Plan({start_waypoint_id, candidates_});
  if (!plan.ok()) return plan.status();
  if (plan->empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("no stop can be reached from ", start_waypoint_id));
  }
  plan_ = *std::move(plan);
  next_ = 0;
  for (const OrderedStop& stop : plan_) first_belief_[stop.waypoint_id] = stop.score;
  belief_ = pass_mass_ = first_belief_;
  max_stops_ = config_.max_stops_per_stop * static_cast<int>(first_belief_.size()) + 1;
  second_pass_left_ =
      config_.side_views == SideViews::kSecondPass || config_.side_views == SideViews::kWhenWorthIt;
  return absl::OkStatus();
}

absl::Status SearchPolicy::PlanFrom(const std::string& here,
                                    const std::map<std::string, double>& belief) {
  PlanInput input{here, {}};
  for (const Candidate& c : candidates_) {
    auto b = belief.find(c.waypoint_id);
    const double mass = candidate_mass_[c.waypoint_id];
    if (b == belief.end() || mass <= 0) continue;
    input.objects.push_back({c.label, c.waypoint_id, c.probability * b->second / mass});
  }
  absl::StatusOr<std::vector<OrderedStop>> plan = planner_->Plan(input);
  if (!plan.ok()) return plan.status();
  plan_ = *std::move(plan);
  next_ = 0;
  return absl::OkStatus();
}

absl::StatusOr<std::optional<Visit>> SearchPolicy::Next(const std::string& here) {
  for (;;) {
    if (stops_visited_ >= max_stops_) {
      ending_ = Ending::kStopLimit;
      return std::nullopt;
    }
    while (ending_ == Ending::kSearching && next_ < plan_.size()) {
      const std::string& waypoint = plan_[next_++].waypoint_id;
      if (!config_.replan && searched_.count(waypoint)) continue;
      Visit visit;
      visit.waypoint_id = waypoint;
      visit.index = ++stops_visited_;
      visit.probability = first_belief_[waypoint];
      visit.second_pass = second_pass_;
      visit.from_waypoint = !second_pass_;
      visit.side_views = second_pass_ || config_.side_views == SideViews::kEveryStop ||
                         SideViewsPayNow(next_ - 1);
      if (visit.side_views && !second_pass_) side_viewed_.insert(waypoint);
      return visit;
    }
    if (ending_ == Ending::kSearching) ending_ = Ending::kExhausted;
    if (!second_pass_left_ || searched_.empty()) return std::nullopt;
    // The second pass: the stops searched in vain, again, from beside the remembered objects (the
    // waypoint's looks are done), planned from here with their first beliefs; the give-up rule
    // anew.
    second_pass_left_ = false;
    second_pass_ = true;
    double total = 0;
    // A stop already seen from beside its objects needs no second look.
    std::set<std::string> again;
    for (const std::string& w : searched_)
      if (!side_viewed_.count(w)) again.insert(w);
    for (const std::string& w : again) total += first_belief_[w];
    if (!(total > 0)) return std::nullopt;
    pass_mass_.clear();
    for (const std::string& w : again) pass_mass_[w] = first_belief_[w] / total;
    belief_ = pass_mass_;
    searched_.clear();
    progress_ = 0;
    ending_ = Ending::kSearching;
    if (absl::Status planned = PlanFrom(here, belief_); !planned.ok()) return planned;
  }
}

absl::Status SearchPolicy::SearchedInVain(const Visit& visit) {
  const std::string& waypoint = visit.waypoint_id;
  if (searched_.insert(waypoint).second) progress_ += pass_mass_[waypoint];
  if (GivenUp()) {
    ending_ = Ending::kGaveUp;
    return absl::OkStatus();
  }
  if (!config_.replan) return absl::OkStatus();
  // Not seen here: the stop keeps only the chance that the detector missed the target, the belief
  // is renormalised and the rest planned again from here.
  belief_[waypoint] *= config_.miss_rate;
  double total = 0;
  for (const auto& [w, b] : belief_) total += b;
  std::map<std::string, double> remaining, unsearched;
  for (const auto& [w, b] : belief_) {
    if (w == waypoint || b <= 1e-9 || !(total > 0)) continue;
    remaining[w] = b / total;
    if (!searched_.count(w)) unsearched[w] = b / total;
  }
  // eq. 3 and the ordering rules visit every planned stop whatever its probability, so a searched
  // stop holding only the miss chance would be walked back to whenever it is near (measured:
  // losae+replan went back and forth between neighbours for 70 stops). Those objectives search
  // again only once every stop has been searched.
  if (!config_.revisit_searched && !unsearched.empty()) remaining = std::move(unsearched);
  if (remaining.empty()) {
    plan_.clear();
    next_ = 0;
    return absl::OkStatus();
  }
  return PlanFrom(waypoint, remaining);
}

std::vector<std::string> SearchPolicy::StopsThroughGiveUp(size_t from_index, double mass,
                                                           std::set<std::string> listed) const {
  std::vector<std::string> stops;
  for (size_t i = from_index; i < plan_.size() && mass < config_.stop_mass - 1e-12; ++i) {
    const std::string& waypoint = plan_[i].waypoint_id;
    const bool searched = searched_.count(waypoint) > 0;
    if ((!config_.replan && searched) || !listed.insert(waypoint).second) continue;
    stops.push_back(waypoint);
    if (!searched) mass += PassMass(waypoint);
  }
  return stops;
}

double SearchPolicy::PassMass(const std::string& waypoint) const {
  auto m = pass_mass_.find(waypoint);
  return m == pass_mass_.end() ? 0.0 : m->second;
}

std::vector<StopAhead> SearchPolicy::Ahead(bool current_unsearched) const {
  std::vector<StopAhead> ahead;
  if (ending_ != Ending::kSearching) return ahead;
  const double total = TotalWeight();
  if (!(total > 0)) return ahead;
  const size_t first = current_unsearched && next_ > 0 ? next_ - 1 : next_;
  for (const std::string& waypoint : StopsThroughGiveUp(first, progress_, {}))
    ahead.push_back({waypoint, Weight(waypoint) / total});
  return ahead;
}

// Not found so far: a stop searched in vain keeps the chance that the detector missed the target
// (a re-plan has already put that into belief_).
double SearchPolicy::Weight(const std::string& waypoint) const {
  auto b = belief_.find(waypoint);
  if (b == belief_.end()) return 0;
  return !config_.replan && searched_.count(waypoint) ? b->second * config_.miss_rate : b->second;
}

double SearchPolicy::TotalWeight() const {
  double total = 0;
  for (const auto& [w, b] : belief_) total += Weight(w);
  return total;
}

bool SearchPolicy::SideViewsPayNow(size_t plan_index) const {
  if (!costs_.has_value() || second_pass_ || config_.side_views != SideViews::kWhenWorthIt ||
      !(config_.miss_rate > 0) || plan_index >= plan_.size())
    return false;
  const std::string& stop = plan_[plan_index].waypoint_id;
  const double total = TotalWeight();
  if (!(total > 0)) return false;
  const double here = Weight(stop) / total;
  // The chance that the target is here after all once the waypoint's looks missed it.
  const double missed_here = here * config_.miss_rate / (1 - here + here * config_.miss_rate);
  // Without side views now, a target here is found only after the rest of this pass (up to where
  // the give-up rule ends it) and the walk back.
  double back_in_s = 0;
  std::string from = stop;
  const double mass = progress_ + (searched_.count(stop) ? 0.0 : PassMass(stop));
  for (const std::string& w : StopsThroughGiveUp(plan_index + 1, mass, {stop})) {
    back_in_s += costs_->WalkSeconds(from, w) + costs_->ScanSeconds(w);
    from = w;
  }
  back_in_s += costs_->WalkSeconds(from, stop);
  return missed_here * back_in_s > (1 - missed_here) * costs_->SideViewSeconds(stop);
}

}  // namespace losae::search
