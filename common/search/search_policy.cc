#include "common/search/search_policy.h"

#include <algorithm>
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

absl::StatusOr<Coverage> ParseCoverage(const std::string& name) {
  if (name == "every_waypoint") return Coverage::kEveryWaypoint;
  if (name == "remembered_places") return Coverage::kRememberedPlaces;
  return absl::InvalidArgumentError(absl::StrCat(
      "coverage must be one of every_waypoint, remembered_places, not \"", name, "\""));
}

const char* EndingName(Ending ending) {
  switch (ending) {
    case Ending::kSearching: return "searching";
    case Ending::kGaveUp: return "give-up mass reached";
    case Ending::kExhausted: return "every planned stop searched";
    case Ending::kStopLimit: return "stop limit";
    case Ending::kCoverageComplete: return "coverage complete";
    case Ending::kBudget: return "budget spent";
  }
  return "unknown";
}

absl::Status SearchConfig::Validate() const {
  if (!(stop_mass > 0 && stop_mass <= 1))
    return absl::InvalidArgumentError("stop_mass must be in (0, 1]");
  if (!(planned_mass > 0 && planned_mass <= 1))
    return absl::InvalidArgumentError("planned_mass must be in (0, 1]");
  if (!(unremembered_mass >= 0 && unremembered_mass < 1))
    return absl::InvalidArgumentError("unremembered_mass must be in [0, 1)");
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

namespace {

// Each object's share of its stop's probability (evenly when none has any).
std::vector<double> Shares(const std::vector<StopObject>& objects) {
  double mass = 0;
  for (const StopObject& o : objects) mass += std::max(0.0, o.probability);
  std::vector<double> shares;
  for (const StopObject& o : objects)
    shares.push_back(mass > 0 ? std::max(0.0, o.probability) / mass : 1.0 / objects.size());
  return shares;
}

double MissBy(const StopObject& object, double miss_rate) {
  return 1 - (1 - miss_rate) * (1 - object.hidden);
}

}  // namespace

double SearchCosts::MissAt(const std::string& waypoint, double miss_rate) const {
  auto here = stop_objects.find(waypoint);
  if (here == stop_objects.end() || here->second.empty()) return miss_rate;
  const std::vector<double> shares = Shares(here->second);
  double miss = 0;
  for (size_t i = 0; i < shares.size(); ++i) miss += shares[i] * MissBy(here->second[i], miss_rate);
  return miss;
}

double SearchCosts::SideViewSeconds(int objects) const {
  return search::SideViewSeconds(time, looks, objects);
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
    // A share of the map with nothing remembered in it (a fleet's robot given only places no
    // memory points at): its coverage alone, each place looked round once.
    if (config_.coverage != Coverage::kEveryWaypoint || map_waypoints_.empty()) {
      return absl::FailedPreconditionError(
          "no remembered object has a positive probability: nothing to search");
    }
    plan_.clear();
    next_ = 0;
    max_stops_ = 0;
    for (const std::string& w : map_waypoints_)
      mass_.around[w] = 1.0 / static_cast<double>(map_waypoints_.size());
    second_pass_left_ = false;
    return absl::OkStatus();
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
  // A moved neighbour may stand anywhere: the unremembered mass is spread over every waypoint,
  // those with remembered objects too (their looks are aimed at what is remembered; only a look
  // around searches the rest).
  const bool around = config_.coverage == Coverage::kEveryWaypoint && !map_waypoints_.empty();
  const double elsewhere = around ? config_.unremembered_mass : 0.0;
  for (const auto& [w, b] : first_belief_) mass_.at[w] = (1 - elsewhere) * b;
  if (around) {
    std::set<std::string> every(map_waypoints_.begin(), map_waypoints_.end());
    for (const auto& [w, b] : first_belief_) every.insert(w);
    for (const std::string& w : every)
      mass_.around[w] = elsewhere / static_cast<double>(every.size());
  }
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
  if (ending_ == Ending::kBudget) return std::nullopt;
  last_from_ = here;
  for (;;) {
    // The bound is on the planned passes: the coverage tail visits each place once.
    if (!in_tail_ && stops_visited_ >= max_stops_) {
      if (!Covering()) {
        ending_ = Ending::kStopLimit;
        return std::nullopt;
      }
      plan_.clear();
      next_ = 0;
    }
    while (!in_tail_ && ending_ == Ending::kSearching && next_ < plan_.size()) {
      const std::string& waypoint = plan_[next_++].waypoint_id;
      if (!config_.replan && searched_.count(waypoint)) continue;
      Visit visit;
      visit.waypoint_id = waypoint;
      visit.index = ++stops_visited_;
      visit.probability = first_belief_[waypoint];
      visit.second_pass = second_pass_;
      visit.from_waypoint = !second_pass_;
      visit.side_views = second_pass_ || config_.side_views == SideViews::kEveryStop;
      if (!visit.side_views) {
        if (std::optional<std::vector<std::string>> now = SideViewsWorthNow(next_ - 1)) {
          visit.side_views = true;
          visit.side_view_labels = *std::move(now);
        }
      }
      // Beside some of its objects only: the others' side views are still to come.
      if (visit.side_views && !second_pass_ && visit.side_view_labels.empty())
        side_viewed_.insert(waypoint);
      return visit;
    }
    if (Covering()) {
      if (!in_tail_) {
        in_tail_ = true;
        tail_ = TailItems(searched_ever_, side_viewed_);
      }
      return NextInTail(here);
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

void SearchPolicy::NeighboursMissing(const std::string& waypoint_id, double share) {
  if (!Covering() || !(share > 0)) return;
  auto at = mass_.at.find(waypoint_id);
  if (at == mass_.at.end()) return;
  std::vector<std::string> open;
  for (const auto& [w, m] : mass_.around)
    if (w != waypoint_id && !looked_around_.count(w)) open.push_back(w);
  if (open.empty()) return;
  const double moved = std::min(1.0, share) * at->second;
  at->second -= moved;
  for (const std::string& w : open) mass_.around[w] += moved / static_cast<double>(open.size());
  if (in_tail_) return;
  double planned_left = 0, around = 0;
  for (const auto& [w, m] : mass_.at)
    if (w != waypoint_id && !searched_ever_.count(w)) planned_left += m;
  for (const std::string& w : open) around += mass_.around[w];
  if (planned_left < around) neighbours_left_ = true;
}

absl::Status SearchPolicy::SearchedInVain(const Visit& visit) {
  const std::string& waypoint = visit.waypoint_id;
  if (visit.coverage_tail) {
    for (const TailItem& item : current_tail_group_) {
      if (item.kind == TailKind::kLookAround) looked_around_.insert(waypoint);
      if (item.kind == TailKind::kFirstLook) searched_ever_.insert(waypoint);
    }
    (void)VisitInVain(current_tail_group_, &mass_);
    AddFollowUps(current_tail_group_, &tail_);
    current_tail_group_.clear();
    progress_ = 1 - TotalMass();
    return absl::OkStatus();
  }
  if (visit.from_waypoint && first_belief_.count(waypoint)) searched_ever_.insert(waypoint);
  if (auto m = mass_.at.find(waypoint); m != mass_.at.end()) m->second *= config_.miss_rate;
  if (searched_.insert(waypoint).second) progress_ += pass_mass_[waypoint];
  if (GivenUp() || neighbours_left_) {
    if (Covering()) {
      // The planned part is over: the coverage tail takes the rest.
      plan_.clear();
      next_ = 0;
    } else {
      ending_ = Ending::kGaveUp;
    }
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
  for (size_t i = from_index; i < plan_.size() && mass < PassEndMass() - 1e-12; ++i) {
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
  if (Covering()) {
    // What the search has left to do, if nothing is found: the planned stops, then the tail.
    const double total = TotalMass();
    if (!(total > 0)) return ahead;
    PlaceMass mass = mass_;
    auto visit = [&](const std::string& w) {
      Visit first_look;
      first_look.waypoint_id = w;
      first_look.side_views = config_.side_views == SideViews::kEveryStop;
      ahead.push_back({w, mass.at[w] / total, VisitSeconds(CostsOrDefault(), first_look)});
      mass.at[w] *= config_.miss_rate;
    };
    std::string from = last_from_;
    std::vector<TailItem> items = tail_;
    if (in_tail_) {
      if (current_unsearched && !current_tail_group_.empty()) {
        from = current_tail_group_.front().waypoint_id;
        const double left = VisitInVain(current_tail_group_, &mass);
        ahead.push_back(
            {from, left / total, VisitSeconds(CostsOrDefault(), TailVisit(current_tail_group_))});
        AddFollowUps(current_tail_group_, &items);
      }
    } else {
      const size_t first = current_unsearched && next_ > 0 ? next_ - 1 : next_;
      std::set<std::string> searched = searched_ever_;
      for (const std::string& w : StopsThroughGiveUp(first, progress_, {})) {
        visit(w);
        searched.insert(w);
        from = w;
      }
      items = TailItems(searched, side_viewed_);
    }
    for (StopAhead stop : TailOrder(from, std::move(items), &mass)) {
      stop.probability /= total;
      ahead.push_back(std::move(stop));
    }
    return ahead;
  }
  const double total = TotalWeight();
  if (!(total > 0)) return ahead;
  const size_t first = current_unsearched && next_ > 0 ? next_ - 1 : next_;
  for (const std::string& waypoint : StopsThroughGiveUp(first, progress_, {})) {
    Visit visit;
    visit.waypoint_id = waypoint;
    visit.from_waypoint = !second_pass_;
    visit.side_views = second_pass_ || config_.side_views == SideViews::kEveryStop;
    ahead.push_back({waypoint, Weight(waypoint) / total, VisitSeconds(CostsOrDefault(), visit)});
  }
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

double SearchPolicy::SecondsUntilBack(size_t plan_index) const {
  const SearchCosts& costs = CostsOrDefault();
  const std::string& stop = plan_[plan_index].waypoint_id;
  double seconds = 0;
  std::string from = stop;
  const double progress = progress_ + (searched_.count(stop) ? 0.0 : PassMass(stop));
  const std::vector<std::string> rest = StopsThroughGiveUp(plan_index + 1, progress, {stop});
  if (!Covering()) {
    // The rest of this pass (up to where the give-up rule ends it), then the walk back.
    for (const std::string& w : rest) {
      seconds += costs.WalkSeconds(from, w) + costs.ScanSeconds(w);
      from = w;
    }
    return seconds + costs.WalkSeconds(from, stop);
  }
  // Covering: the search comes back when its coverage tail, in its own order (best gain per
  // second first, as Ahead() forecasts it), reaches this stop's side views; by then the other
  // stops' misses have left them less likely and this one's more, so that can come after the
  // first looks and looks round of other places (a shed 20 m off, its look round first).
  PlaceMass mass = mass_;
  mass.at[stop] *= config_.miss_rate;
  std::set<std::string> searched = searched_ever_;
  searched.insert(stop);
  for (const std::string& w : rest) {
    Visit first_look;
    first_look.waypoint_id = w;
    seconds += costs.WalkSeconds(from, w) + VisitSeconds(costs, first_look);
    mass.at[w] *= config_.miss_rate;
    searched.insert(w);
    from = w;
  }
  for (const StopAhead& visit : TailOrder(from, TailItems(searched, side_viewed_), &mass)) {
    seconds += costs.WalkSeconds(from, visit.waypoint_id);
    if (visit.waypoint_id == stop) return seconds;
    seconds += visit.look_seconds;
    from = visit.waypoint_id;
  }
  return seconds + costs.WalkSeconds(from, stop);
}

std::optional<std::vector<std::string>> SearchPolicy::SideViewsWorthNow(size_t plan_index) const {
  if (!costs_.has_value() || second_pass_ || config_.side_views != SideViews::kWhenWorthIt ||
      plan_index >= plan_.size())
    return std::nullopt;
  const std::string& stop = plan_[plan_index].waypoint_id;
  const double miss = costs_->MissAt(stop, config_.miss_rate);
  const double total = TotalWeight();
  if (!(miss > 0) || !(total > 0)) return std::nullopt;
  const double here = Weight(stop) / total;
  // The chance that the target is here after all once the waypoint's looks missed it.
  const double missed_here = here * miss / (1 - here + here * miss);
  const double back_in_s = SecondsUntilBack(plan_index);
  auto objects = costs_->stop_objects.find(stop);
  if (objects == costs_->stop_objects.end() || objects->second.empty()) {
    if (missed_here * back_in_s > (1 - missed_here) * costs_->SideViewSeconds(stop))
      return std::vector<std::string>{};
    return std::nullopt;
  }
  // Object by object: the chance that the target lies by it, unseen, and the side views of it
  // alone.
  const std::vector<double> shares = Shares(objects->second);
  const double one = costs_->SideViewSeconds(1);
  std::vector<std::string> worth;
  for (size_t i = 0; i < shares.size(); ++i) {
    const double missed_by = missed_here * shares[i] * MissBy(objects->second[i], config_.miss_rate) / miss;
    if (missed_by * back_in_s > (1 - missed_by) * one) worth.push_back(objects->second[i].label);
  }
  if (worth.empty()) return std::nullopt;
  return worth;
}

std::vector<SearchPolicy::TailItem> SearchPolicy::TailItems(
    const std::set<std::string>& searched, const std::set<std::string>& side_viewed) const {
  std::vector<TailItem> items;
  for (const auto& [w, b] : first_belief_)
    if (!searched.count(w)) items.push_back({w, TailKind::kFirstLook});
  if (SideViewsLater()) {
    for (const std::string& w : searched)
      if (!side_viewed.count(w)) items.push_back({w, TailKind::kSideViews});
  }
  for (const auto& [w, m] : mass_.around)
    if (!looked_around_.count(w)) items.push_back({w, TailKind::kLookAround});
  return items;
}

LookWork VisitWork(const SearchCosts& costs, const Visit& visit) {
  const int objects = costs.ObjectsAt(visit.waypoint_id);
  LookWork work;
  if (visit.from_waypoint || visit.look_around) work.stops = 1;
  if (visit.from_waypoint) work.object_looks += objects;
  if (visit.side_views) {
    const int beside = visit.side_view_labels.empty()
                           ? objects
                           : std::min(objects, static_cast<int>(visit.side_view_labels.size()));
    work.object_looks += 2.0 * beside;
    work.walk_m += beside * SideViewWalkM(costs.looks);
  }
  if (visit.look_around) work.object_looks += LookAroundObjectLooks(costs.looks);
  return work;
}

double WorkSeconds(const TimeModel& time, const LookWork& work) {
  return work.stops * time.scan_seconds_per_stop + work.object_looks * time.scan_seconds_per_object +
         work.walk_m / time.walk_speed_mps;
}

double VisitSeconds(const SearchCosts& costs, const Visit& visit) {
  return WorkSeconds(costs.time, VisitWork(costs, visit));
}

Visit SearchPolicy::TailVisit(const std::vector<TailItem>& group) const {
  Visit visit;
  visit.coverage_tail = true;
  visit.from_waypoint = false;
  for (const TailItem& item : group) {
    visit.waypoint_id = item.waypoint_id;
    const bool remembered = first_belief_.count(item.waypoint_id) > 0;
    switch (item.kind) {
      case TailKind::kFirstLook:
        visit.from_waypoint = true;
        visit.side_views |= config_.side_views == SideViews::kEveryStop;
        break;
      case TailKind::kSideViews:
        visit.side_views = visit.second_pass = true;
        break;
      case TailKind::kLookAround:
        visit.look_around = true;
        // Objects there no belief pointed to are looked at too; a stop's were already.
        visit.from_waypoint |= !remembered;
        break;
    }
  }
  return visit;
}

std::vector<SearchPolicy::TailItem> SearchPolicy::TakeAt(std::vector<TailItem>* items,
                                                         size_t index) {
  const std::string waypoint = (*items)[index].waypoint_id;
  std::vector<TailItem> group = {(*items)[index]};
  items->erase(items->begin() + static_cast<std::ptrdiff_t>(index));
  for (auto it = items->begin(); it != items->end();) {
    if (it->waypoint_id == waypoint) {
      group.push_back(*it);
      it = items->erase(it);
    } else {
      ++it;
    }
  }
  return group;
}

void SearchPolicy::AddFollowUps(const std::vector<TailItem>& group,
                                std::vector<TailItem>* items) const {
  const Visit visit = TailVisit(group);
  const bool first_look = std::any_of(group.begin(), group.end(), [](const TailItem& item) {
    return item.kind == TailKind::kFirstLook;
  });
  if (first_look && !visit.side_views && SideViewsLater())
    items->push_back({visit.waypoint_id, TailKind::kSideViews});
}

double SearchPolicy::VisitInVain(const std::vector<TailItem>& group, PlaceMass* mass) const {
  double before = 0;
  for (const TailItem& item : group) {
    double& left = mass->Of(item);
    before += left;
    left *= config_.miss_rate;
  }
  return before;
}

const SearchCosts& SearchPolicy::CostsOrDefault() const {
  static const SearchCosts kNoCosts;
  return costs_.has_value() ? *costs_ : kNoCosts;
}

double SearchPolicy::TailSeconds(const std::string& from, const TailItem& item) const {
  const SearchCosts& costs = CostsOrDefault();
  return costs.WalkSeconds(from, item.waypoint_id) + VisitSeconds(costs, TailVisit({item}));
}

std::optional<size_t> SearchPolicy::BestTailItem(const std::string& from,
                                                 const std::vector<TailItem>& items,
                                                 const PlaceMass& mass) const {
  std::optional<size_t> best;
  double best_rate = -1, best_seconds = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    const double seconds = std::max(1e-6, TailSeconds(from, items[i]));
    const double rate = mass.Get(items[i]) / seconds;
    // Places nothing points to weigh the same: the nearest first.
    if (rate > best_rate + 1e-15 || (std::abs(rate - best_rate) <= 1e-15 && seconds < best_seconds)) {
      best = i;
      best_rate = rate;
      best_seconds = seconds;
    }
  }
  return best;
}

std::vector<StopAhead> SearchPolicy::TailOrder(std::string from, std::vector<TailItem> items,
                                               PlaceMass* mass) const {
  std::vector<StopAhead> order;
  while (std::optional<size_t> best = BestTailItem(from, items, *mass)) {
    const std::vector<TailItem> group = TakeAt(&items, *best);
    from = group.front().waypoint_id;
    order.push_back(
        {from, VisitInVain(group, mass), VisitSeconds(CostsOrDefault(), TailVisit(group))});
    AddFollowUps(group, &items);
  }
  return order;
}

absl::StatusOr<std::optional<Visit>> SearchPolicy::NextInTail(const std::string& here) {
  current_tail_group_.clear();
  last_from_ = here;
  std::optional<size_t> best = BestTailItem(here, tail_, mass_);
  if (!best.has_value()) {
    ending_ = Ending::kCoverageComplete;
    return std::nullopt;
  }
  current_tail_group_ = TakeAt(&tail_, *best);
  Visit visit = TailVisit(current_tail_group_);
  visit.index = ++stops_visited_;
  double here_mass = 0;
  for (const TailItem& item : current_tail_group_) here_mass += mass_.Get(item);
  const double total = TotalMass();
  visit.probability = total > 0 ? here_mass / total : 0.0;
  return visit;
}

double SearchPolicy::PlaceMass::Get(const TailItem& item) const {
  const std::map<std::string, double>& kind = item.kind == TailKind::kLookAround ? around : at;
  auto m = kind.find(item.waypoint_id);
  return m == kind.end() ? 0.0 : m->second;
}

double SearchPolicy::PlaceMass::Total() const {
  double total = 0;
  for (const auto& [w, m] : at) total += m;
  for (const auto& [w, m] : around) total += m;
  return total;
}

double SearchPolicy::TotalMass() const { return mass_.Total(); }

std::vector<std::string> SearchPolicy::Unsearched() const {
  std::set<std::string> left;
  for (const auto& [w, b] : first_belief_)
    if (!searched_ever_.count(w)) left.insert(w);
  if (config_.coverage == Coverage::kEveryWaypoint) {
    for (const std::string& w : map_waypoints_)
      if (!first_belief_.count(w) && !looked_around_.count(w)) left.insert(w);
  }
  std::vector<std::string> ordered;
  for (const std::string& w : map_waypoints_)
    if (left.erase(w)) ordered.push_back(w);
  ordered.insert(ordered.end(), left.begin(), left.end());
  return ordered;
}

}  // namespace losae::search
