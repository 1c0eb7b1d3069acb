#include "services/orchestrator/core/episode_runner.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "common/logging/log.h"
#include "common/search/belief.h"
#include "common/search/time_left.h"
#include "common/spot_client/robot_error.h"
#include "services/orchestrator/core/episode_store.h"
#include "services/orchestrator/core/proto_time.h"
#include "services/orchestrator/core/service_requests.h"
#include "services/orchestrator/core/stop_scan.h"
#include "services/orchestrator/core/target_grasp.h"
#include "services/planning/core/planner.h"

namespace losae::orchestrator {
namespace {

// The ETA's correction rests on the robot's newest episodes: recent enough to follow a change of
// pace, enough for a 90th percentile.
constexpr int kEtaRecordsUsed = 50;

double SecondsSince(absl::Time start) { return absl::ToDoubleSeconds(absl::Now() - start); }

}  // namespace

EventCounters EpisodeRunner::Counters() const {
  return {progress_, Walked(), stop_.visit.index, stop_count_};
}

void EpisodeRunner::Emit(v1::EpisodeState state, const std::string& message,
                         const std::function<void(v1::EpisodeEvent*)>& details) {
  v1::EpisodeEvent* event = episode_.add_events();
  *event = NewEvent(episode_, state, message, Counters());
  event->set_sequence(episode_.events_size());
  if (details) details(event);
  AddMap(event);
  episode_.set_state(state);
  episode_.set_distance_walked(Walked());
  publish_(episode_);
}

void EpisodeRunner::AddMap(v1::EpisodeEvent* event) {
  // Before the first plan there is no route; a plan's own event has it in `plan`.
  if (policy_ == nullptr || event->has_plan()) {
    if (std::optional<spot::Pose2> pose = deps_.robot->LastPose())
      SetPose(*pose, event->mutable_robot_pose());
    return;
  }
  if (IsTerminal(event->state())) {
    AddMapData(*deps_.robot, view_, nullptr, {}, event);
    return;
  }
  const std::vector<search::StopAhead> ahead = policy_->Ahead(view_.current_unsearched);
  AddMapData(*deps_.robot, view_, found_.has_value() ? nullptr : &ahead, SecondsLeft(), event);
}

std::vector<search::Remembered> EpisodeRunner::RememberedObjects() const {
  std::vector<search::Remembered> objects;
  for (const Instance& inst : instances_)
    objects.push_back({inst.object.label, inst.object.waypoint_id});
  return objects;
}

int EpisodeRunner::ObjectsAt(const std::string& waypoint) const {
  int n = 0;
  for (const Instance& inst : instances_) n += inst.object.waypoint_id == waypoint;
  return n;
}

search::SecondsLeft EpisodeRunner::SecondsLeft() {
  search::TimeModel model = spec_.time;
  if (!Wanted(&v1::FindObjectRequest::has_approach, &v1::FindObjectRequest::approach))
    model.find_seconds = 0;
  if (found_.has_value()) {
    // Found: what is left is the walk up and grasp, then the walk home (from the start of it, or
    // what GraphNav has left).
    double home_s = returning_ ? 0.0 : std::max(0.0, model.find_seconds - SecondsSince(found_at_));
    if (view_.walk_left_m.has_value()) {
      home_s += *view_.walk_left_m / model.walk_speed_mps;
    } else if (ReturnWanted()) {
      home_s += distances_.Distance(here_, episode_.start_waypoint_id()) / model.walk_speed_mps;
    }
    return {home_s, home_s, home_s, 0};
  }
  std::vector<search::LegAhead> legs;
  std::string from = here_;
  for (const search::StopAhead& stop : policy_->Ahead(view_.current_unsearched)) {
    search::LegAhead leg;
    leg.walk_m =
        (legs.empty() && stop.waypoint_id == view_.current && view_.walk_left_m.has_value())
            ? *view_.walk_left_m
            : distances_.Distance(from, stop.waypoint_id);
    leg.objects = ObjectsAt(stop.waypoint_id);
    leg.look_s = stop.look_seconds;
    leg.probability = stop.probability;
    leg.home_m = distances_.Distance(stop.waypoint_id, episode_.start_waypoint_id());
    legs.push_back(leg);
    from = stop.waypoint_id;
  }
  search::SecondsLeft left = search::SecondsLeftDistribution(model, legs, ReturnWanted());
  if (!first_eta_.has_value()) {
    first_eta_ = left;
    first_eta_at_ = absl::Now();
    first_eta_walked_m_ = Walked();
    first_eta_looks_s_ = priced_looks_s_;
  }
  const double model_median = left.median;
  left.mean *= eta_correction_.median_factor;
  left.median *= eta_correction_.median_factor;
  left.expected_error *= eta_correction_.median_factor;
  if (eta_correction_.episodes > 0)
    left.p90 = std::max(left.median, model_median * eta_correction_.p90_factor);
  return left;
}

void EpisodeRunner::EmitLive(const WalkProgress& progress) {
  if (!live_) return;
  if (!progress.remaining_route.empty()) view_.route_ahead = progress.remaining_route;
  view_.walk_left_m = progress.remaining_m;
  EventCounters counters = Counters();
  // The odometer counts a walk when it ends; on the way, the part of the route walked so far.
  counters.walked_m += std::max(0.0, view_.walk_length_m - progress.remaining_m);
  v1::EpisodeEvent event = NewEvent(
      episode_, episode_.state(),
      absl::StrFormat("walking to %s: %.1f m to go", view_.current, progress.remaining_m),
      counters);
  event.set_live(true);
  event.set_sequence(episode_.events_size());
  AddMap(&event);
  if (progress.pose.has_value()) SetPose(*progress.pose, event.mutable_robot_pose());
  live_(event);
}

absl::Status EpisodeRunner::WalkTo(const std::string& waypoint) {
  view_.current = waypoint;
  view_.route_ahead = distances_.Route(here_, waypoint);
  view_.walk_length_m = distances_.Distance(here_, waypoint);
  view_.walk_left_m.reset();
  WalkObserver observer;
  observer.period = config_.live_event_period;
  observer.on_progress = [this](const WalkProgress& progress) { EmitLive(progress); };
  const absl::Time walk_started = absl::Now();
  absl::Status walked = deps_.robot->NavigateTo(waypoint, observer);
  if (walked.ok()) {
    times_seen_.AddWalk(view_.walk_length_m, SecondsSince(walk_started));
  }
  view_.route_ahead.clear();
  view_.walk_left_m.reset();
  view_.walk_length_m = 0;
  return walked;
}

EpisodeRunner::Step EpisodeRunner::Finish(v1::EpisodeState state, const std::string& message,
                                          const std::string& reason) {
  (void)deps_.robot->Stow();
  *episode_.mutable_finished() = NowTimestamp();
  episode_.set_failure_reason(reason);
  if (state == v1::EPISODE_STATE_SUCCEEDED) episode_.set_end_reason(v1::END_REASON_FOUND);
  if (state == v1::EPISODE_STATE_FAILED) episode_.set_end_reason(v1::END_REASON_FAILED);
  if (state == v1::EPISODE_STATE_CANCELLED) episode_.set_end_reason(v1::END_REASON_CANCELLED);
  if (state != v1::EPISODE_STATE_SUCCEEDED && policy_ != nullptr) {
    episode_.clear_unsearched_waypoint_ids();
    for (const std::string& w : policy_->Unsearched()) episode_.add_unsearched_waypoint_ids(w);
  }
  Learn(state);
  Emit(state, message, [&](v1::EpisodeEvent* e) { e->set_failure_reason(reason); });
  return Step::kDone;
}

void EpisodeRunner::Learn(v1::EpisodeState state) {
  if (deps_.learned == nullptr) return;
  // Failing to learn never fails the episode: the next one starts from what was kept.
  if (config_.learn_times) (void)deps_.learned->AddTimes(config_.robot_key, times_seen_);
  // An episode that failed or was cancelled did not run its course: its time says nothing of what
  // the estimate foresaw.
  const bool ran_its_course =
      state == v1::EPISODE_STATE_SUCCEEDED || state == v1::EPISODE_STATE_NOT_FOUND;
  if (first_eta_.has_value() && ran_its_course) {
    const double took =
        config_.learn_times ? SecondsSince(first_eta_at_) : PricedSecondsSinceFirstEta();
    (void)deps_.learned->AddEtaRecord(EtaRecordsKey(),
                                      {first_eta_->median, first_eta_->p90, took});
  }
  if (config_.learn_calibration && state == v1::EPISODE_STATE_SUCCEEDED && found_.has_value() &&
      !raw_belief_.empty())
    (void)deps_.learned->AddCalibrationSample(
        episode_.id(), {raw_belief_, found_->waypoint, VainSearchesOf(found_->waypoint)});
}

std::string EpisodeRunner::EtaRecordsKey() const {
  return config_.learn_times ? config_.robot_key
                             : absl::StrCat(config_.robot_key, " (priced by the time model)");
}

double EpisodeRunner::PricedSecondsSinceFirstEta() const {
  double seconds = std::max(0.0, Walked() - first_eta_walked_m_) / spec_.time.walk_speed_mps +
                   (priced_looks_s_ - first_eta_looks_s_);
  if (found_.has_value() &&
      Wanted(&v1::FindObjectRequest::has_approach, &v1::FindObjectRequest::approach))
    seconds += spec_.time.find_seconds;
  return seconds;
}

void EpisodeRunner::UseLearnedTimeModel() {
  if (deps_.learned != nullptr) {
    absl::StatusOr<std::vector<search::EtaRecord>> records =
        deps_.learned->EtaRecords(EtaRecordsKey(), kEtaRecordsUsed);
    if (records.ok()) eta_correction_ = search::FitEtaCorrection(*records);
  }
  const LearnedTimes times =
      TimesToPriceWith(deps_.learned, config_.robot_key, spec_.time, config_.learn_times);
  spec_.time = times.model;
  v1::TimeModel* out = episode_.mutable_time_model();
  TimeModelToProto(times, out);
  out->set_eta_median_factor(eta_correction_.median_factor);
  out->set_eta_p90_factor(eta_correction_.p90_factor);
  out->set_eta_episodes(eta_correction_.episodes);
}

int EpisodeRunner::VainSearchesOf(const std::string& waypoint) const {
  return static_cast<int>(
      std::count_if(episode_.stops().begin(), episode_.stops().end(), [&](const v1::StopResult& s) {
        return s.waypoint_id() == waypoint && !s.skipped() && !s.found();
      }));
}

search::BeliefCalibration EpisodeRunner::FarmCalibration() {
  search::BeliefCalibration calibration = config_.calibration;
  search::SearchTail tail{spec_.time.miss_rate, spec_.unremembered_mass, 0};
  if (deps_.learned != nullptr && config_.learn_calibration) {
    absl::StatusOr<std::vector<search::CalibrationSample>> samples =
        deps_.learned->CalibrationSamples(config_.calibration_max_episodes);
    if (samples.ok()) {
      calibration = search::FarmCalibration(*samples, config_.calibration,
                                            config_.calibration_min_episodes);
      tail = search::FarmTail(*samples, tail, config_.calibration_min_episodes);
    }
  }
  spec_.time.miss_rate = tail.miss_rate;
  spec_.unremembered_mass = tail.unremembered_mass;
  v1::BeliefCalibration* out = episode_.mutable_calibration();
  out->set_exponent(calibration.exponent);
  out->set_mix(calibration.mix);
  out->set_episodes(calibration.episodes);
  out->set_miss_rate(tail.miss_rate);
  out->set_unremembered_mass(tail.unremembered_mass);
  out->set_tail_episodes(tail.episodes);
  return calibration;
}

std::optional<EpisodeRunner::Step> EpisodeRunner::EndIfRobotStopped(const absl::Status& status) {
  std::optional<std::string> reason = RobotStopReason(status);
  if (!reason.has_value()) return std::nullopt;
  return Finish(v1::EPISODE_STATE_FAILED, absl::StrCat(*reason, ": ", status.message()), *reason);
}

std::optional<EpisodeRunner::Step> EpisodeRunner::ScoreLabels(
    const std::vector<MemoryObject>& objects, std::map<std::string, v1::ScoredObject>* by_label) {
  std::vector<search::Remembered> remembered;
  for (const MemoryObject& o : objects) remembered.push_back({o.label, o.waypoint_id});
  const std::vector<std::string> labels = search::DistinctLabels(remembered);
  const std::string asked =
      episode_.asked_target().empty()
          ? ""
          : absl::StrCat("target ", Target(), " (asked: \"", episode_.asked_target(), "\"); ");
  Emit(v1::EPISODE_STATE_REASONING,
       absl::StrCat(asked, "asking where a ", Target(), " would be, among ", labels.size(),
                    " kinds of remembered objects"));
  const v1::ScoreObjectsRequest request = ScoreObjectsRequestFor(Target(), remembered);
  absl::StatusOr<v1::ScoreObjectsResponse> scores = deps_.reasoning->ScoreObjects(request);
  if (scores.ok()) {
    for (const v1::ScoredObject& s : scores->scores()) (*by_label)[s.label()] = s;
    if (scores->degraded()) {
      episode_.set_degraded(true);
      episode_.set_degraded_reason(scores->degraded_reason());
    }
    return std::nullopt;
  }
  if (scores.status().code() == absl::StatusCode::kInvalidArgument)
    return Failed(absl::StrCat("reasoning refused the request: ", scores.status().message()));
  // No reasoning: every kind of object equally likely, i.e. planning by distance alone.
  episode_.set_degraded(true);
  episode_.set_degraded_reason(absl::StrCat("reasoning unavailable (", scores.status().message(),
                                            "); uniform probabilities"));
  for (const std::string& l : labels) {
    v1::ScoredObject s;
    s.set_label(l);
    s.set_probability(1.0 / static_cast<double>(labels.size()));
    (*by_label)[l] = s;
  }
  return std::nullopt;
}

double EpisodeRunner::FoundPrior(std::optional<FoundRecord>* last) {
  const bool wanted =
      !episode_.request().has_use_found_prior() || episode_.request().use_found_prior();
  absl::StatusOr<std::optional<FoundRecord>> stored = deps_.memory->LastFound(Target());
  if (!wanted || !stored.ok() || !stored->has_value()) return 0;
  *last = *stored;
  const double half_lives = (absl::Now() - (*last)->time) / config_.found_prior_half_life;
  return config_.found_prior_weight * std::pow(0.5, half_lives);
}

EpisodeRunner::Step EpisodeRunner::Reason() {
  absl::StatusOr<std::string> start = deps_.robot->CurrentWaypoint();
  if (!start.ok()) {
    return Finish(v1::EPISODE_STATE_FAILED, "the robot cannot say where it is",
                  std::string(start.status().message()));
  }
  here_ = *start;
  episode_.set_start_waypoint_id(*start);
  absl::StatusOr<std::vector<MemoryObject>> remembered = deps_.memory->List();
  if (remembered.ok()) {
    // What the looks found gone is not there to be near.
    remembered->erase(std::remove_if(remembered->begin(), remembered->end(),
                                     [&](const MemoryObject& o) {
                                       return StateOf(o, config_.memory_policy) == ObjectState::kGone;
                                     }),
                      remembered->end());
  }
  if (!remembered.ok() || remembered->empty()) {
    return Finish(v1::EPISODE_STATE_FAILED, "the object memory is empty: explore first",
                  "empty memory");
  }
  std::map<std::string, v1::ScoredObject> by_label;
  if (std::optional<Step> end = ScoreLabels(*remembered, &by_label)) return *end;
  std::optional<FoundRecord> last;
  const double prior = FoundPrior(&last);
  std::map<std::string, double> p;
  for (const auto& [label, s] : by_label) p[label] = s.probability();
  std::vector<search::Remembered> objects;
  for (const MemoryObject& o : *remembered) objects.push_back({o.label, o.waypoint_id});
  raw_belief_ = search::ShareByInstance(objects, p);
  std::vector<search::Candidate> shares = search::Calibrate(raw_belief_, FarmCalibration());
  std::vector<double> trust;
  const absl::Time now = absl::Now();
  for (const MemoryObject& o : *remembered) {
    trust.push_back(search::TrustOf(config_.memory_trust,
                                    absl::ToDoubleHours(now - o.last_seen), o.misses));
  }
  // What the memory's age and misses take off the neighbours goes to the places nothing
  // remembered points at (the look rounds of the coverage), not to the other neighbours.
  const double doubted = search::WeighByTrust(trust, &shares);
  spec_.unremembered_mass =
      std::min(0.9, spec_.unremembered_mass + (1 - spec_.unremembered_mass) * doubted);
  instances_.clear();
  for (size_t i = 0; i < remembered->size(); ++i)
    instances_.push_back({(*remembered)[i], (1 - prior) * shares[i].probability});
  if (prior > 1e-3) {
    MemoryObject where;
    where.label = absl::StrCat(Target(), " (where last found)");
    where.waypoint_id = last->waypoint_id;
    where.position = last->position;
    instances_.push_back({where, prior});
  }
  episode_.clear_distribution();
  for (const Instance& inst : instances_) {
    v1::ScoredObject* out = episode_.add_distribution();
    if (inst.object.id > 0 && by_label.count(inst.object.label)) *out = by_label[inst.object.label];
    out->set_label(inst.object.label);
    out->set_probability(inst.probability);
    out->set_waypoint_id(inst.object.waypoint_id);
    if (inst.object.id > 0) out->set_object_id(absl::StrCat("o", inst.object.id));
  }
  Emit(v1::EPISODE_STATE_REASONING,
       MostLikelyMessage(
           p,
           absl::StrCat(prior > 1e-3 ? absl::StrFormat("; last found at %s (weight %.2f)",
                                                       last->waypoint_id, prior)
                                     : "",
                        doubted >= 0.005
                            ? absl::StrFormat("; %.0f%% of it on neighbours that may have moved "
                                              "(not seen for long, or missed)",
                                              100 * doubted)
                            : ""),
           episode_.degraded()),
       [&](v1::EpisodeEvent* e) { *e->mutable_distribution() = episode_.distribution(); });
  return Step::kPlan;
}

absl::StatusOr<std::vector<search::OrderedStop>> EpisodeRunner::ServicePlanner::Plan(
    const search::PlanInput& input) {
  return runner_->PlanWithService(input);
}

absl::StatusOr<std::vector<search::OrderedStop>> EpisodeRunner::PlanWithService(
    const search::PlanInput& input) {
  const v1::FindObjectRequest& req = episode_.request();
  v1::PlanSearchRequest request = PlanRequestFor(
      deps_.robot->graph_proto(), input, {req.method(), req.solver(), spec_.time, config_.plan_budget_ms});
  if (req.method() == "room_search") {
    if (!room_inputs_.has_value()) {
      RoomSearchInputs asked =
          AskRoomSearchInputs(*deps_.reasoning, Target(), deps_.robot->rooms(), RememberedObjects());
      if (asked.degraded) {
        episode_.set_degraded(true);
        episode_.set_degraded_reason(
            "room search without reasoning: rooms and similarities unavailable");
      }
      room_inputs_ = std::move(asked.inputs);
    }
    *request.mutable_rooms() = room_inputs_->rooms();
    *request.mutable_similarity() = room_inputs_->similarity();
  }
  absl::StatusOr<v1::PlanSearchResponse> plan = deps_.planning->PlanSearch(request);
  if (!plan.ok()) return plan.status();
  *episode_.add_plans() = *plan;
  stop_count_ = stop_.visit.index + plan->stops_size();
  Emit(v1::EPISODE_STATE_PLANNING, PlanMessage(req.method(), input.start_waypoint_id, *plan),
       [&](v1::EpisodeEvent* e) { *e->mutable_plan() = *plan; });
  return StopsOf(*plan);
}

EpisodeRunner::Step EpisodeRunner::Plan() {
  // A share (FindObjectRequest.waypoint_ids): the belief over its waypoints, its waypoints the
  // coverage.
  const std::set<std::string> share(episode_.request().waypoint_ids().begin(),
                                    episode_.request().waypoint_ids().end());
  const auto in_share = [&](const std::string& waypoint) {
    return share.empty() || share.count(waypoint) > 0;
  };
  std::vector<search::Candidate> candidates;
  for (const Instance& inst : instances_) {
    if (in_share(inst.object.waypoint_id))
      candidates.push_back({inst.object.label, inst.object.waypoint_id, inst.probability});
  }
  policy_ = std::make_unique<search::SearchPolicy>(spec_.Policy(), std::move(candidates), &planner_);
  const world::WaypointGraph& graph = deps_.robot->graph();
  std::map<std::string, geometry::Vec3> standing;
  for (int i = 0; i < graph.size(); ++i) standing[graph.id(i)] = {graph.x(i), graph.y(i), 0};
  std::vector<search::PlacedCandidate> placed;
  for (const Instance& inst : instances_)
    placed.push_back(
        {inst.object.label, inst.object.waypoint_id, inst.object.position, inst.probability});
  costs_ = spec_.Costs(distances_.AsFunction(), search::ObjectsAt(RememberedObjects()),
                       search::StopObjects(spec_.looks, standing, placed));
  policy_->set_costs(costs_);
  std::vector<std::string> waypoints;
  for (int i = 0; i < graph.size(); ++i) {
    if (in_share(graph.id(i))) waypoints.push_back(graph.id(i));
  }
  policy_->set_map_waypoints(std::move(waypoints));
  if (absl::Status begun = policy_->Begin(here_); !begun.ok())
    return Failed(absl::StrCat("planning failed: ", begun.message()));
  return Step::kNavigate;
}

EpisodeRunner::Step EpisodeRunner::NotFound() {
  switch (policy_->ending()) {
    case search::Ending::kGaveUp: episode_.set_end_reason(v1::END_REASON_GAVE_UP); break;
    case search::Ending::kStopLimit: episode_.set_end_reason(v1::END_REASON_STOP_LIMIT); break;
    case search::Ending::kBudget: episode_.set_end_reason(v1::END_REASON_BUDGET); break;
    default: episode_.set_end_reason(v1::END_REASON_COVERAGE_COMPLETE); break;
  }
  const search::EndVerdict verdict = search::JudgeEnd(policy_->ending(), evidence_);
  if (!verdict.not_found) {
    // The places it asks for were not all searched: nothing says the target is not there.
    return Finish(v1::EPISODE_STATE_FAILED,
                  absl::StrCat("could not search every place it had to: ", verdict.cause,
                               "; the target may be at one not searched"),
                  verdict.failure_reason);
  }
  return Finish(v1::EPISODE_STATE_NOT_FOUND,
                NotFoundMessage({policy_->ending(), policy_->progress(), spec_.stop_mass,
                                 policy_->max_stops(), stop_.visit.index, skipped_,
                                 policy_->Unsearched(), budget_note_}));
}

bool EpisodeRunner::BudgetSpent() {
  const v1::FindObjectRequest& req = episode_.request();
  if (req.max_distance_m() > 0 && Walked() >= req.max_distance_m()) {
    budget_note_ = absl::StrFormat("%.0f m walked (budget %.0f m)", Walked(), req.max_distance_m());
    return true;
  }
  const double elapsed = SecondsSince(started_);
  if (req.max_seconds() > 0 && elapsed >= req.max_seconds()) {
    budget_note_ = absl::StrFormat("%.0f s passed (budget %.0f s)", elapsed, req.max_seconds());
    return true;
  }
  return false;
}

EpisodeRunner::Step EpisodeRunner::Navigate() {
  if (BudgetSpent()) policy_->EndOnBudget();
  absl::StatusOr<std::optional<search::Visit>> next = policy_->Next(here_);
  if (!next.ok()) return Failed(absl::StrCat("planning failed: ", next.status().message()));
  if (!next->has_value()) return NotFound();
  if ((*next)->coverage_tail && !stop_.visit.coverage_tail) {
    Emit(v1::EPISODE_STATE_PLANNING,
         "not seen at the likely places: searching every place left, the most promising per "
         "second first");
  } else if ((*next)->second_pass && !stop_.visit.second_pass) {
    Emit(v1::EPISODE_STATE_PLANNING,
         "not seen from the waypoints: searching the stops again from beside the remembered "
         "objects");
  }
  stop_.visit = **next;
  stop_.started = absl::Now();
  stop_.record = v1::StopResult();
  stop_.observations = StopObservations(config_.visibility);
  stop_.missed_ids.clear();
  stop_.record.set_index(stop_.visit.index);
  stop_.record.set_waypoint_id(stop_.visit.waypoint_id);
  stop_.record.set_probability(stop_.visit.probability);
  stop_.record.set_from_waypoint(stop_.visit.from_waypoint);
  stop_.record.set_side_views(stop_.visit.side_views);
  for (const std::string& label : stop_.visit.side_view_labels) stop_.record.add_side_view_labels(label);
  stop_.record.set_looked_around(stop_.visit.look_around);
  progress_ = policy_->progress();
  view_.current = stop_.visit.waypoint_id;
  view_.current_unsearched = true;
  view_.looking_at.clear();
  view_.route_ahead = distances_.Route(here_, view_.current);
  Emit(v1::EPISODE_STATE_NAVIGATING,
       absl::StrFormat("to stop %d of %d: %s (p = %.2f)", stop_.visit.index, stop_count_,
                       stop_.visit.waypoint_id, stop_.visit.probability));
  absl::Status moved = WalkTo(stop_.visit.waypoint_id);
  if (!moved.ok()) {
    if (std::optional<Step> end = EndIfRobotStopped(moved)) return *end;
    ++skipped_;
    const bool unreachable = RobotUnreachable(moved);
    if (std::optional<Step> end =
            SkipStop(unreachable ? search::Unsearched::kRobotUnreachable
                                 : search::Unsearched::kNotReached,
                     absl::StrCat(unreachable ? "the robot did not answer: "
                                              : "navigation failed twice: ",
                                  moved.message())))
      return *end;
    Emit(v1::EPISODE_STATE_NAVIGATING,
         absl::StrCat("skipped ", stop_.visit.waypoint_id, ": ", stop_.record.skip_reason()),
         [&](v1::EpisodeEvent* e) { *e->mutable_stop() = stop_.record; });
    return Step::kNavigate;
  }
  here_ = stop_.visit.waypoint_id;
  return Step::kScan;
}

bool EpisodeRunner::RobotUnreachable(const absl::Status& failure) {
  // UNAVAILABLE may be one of the robot's services (the camera, GraphNav) or the robot itself:
  // the robot that still answers for its state is reachable.
  return spot::IsRobotError(failure, spot::RobotError::kUnavailable) &&
         !deps_.robot->Status().ok();
}

std::optional<EpisodeRunner::Step> EpisodeRunner::SkipStop(search::Unsearched why,
                                                           const std::string& reason) {
  view_.current_unsearched = false;
  view_.looking_at.clear();
  stop_.record.set_skipped(true);
  stop_.record.set_skip_reason(reason);
  CloseStop();
  evidence_.NotSearched(stop_.visit.waypoint_id, why);
  if (evidence_.not_searched_in_a_row() < config_.unsearched_stops_in_a_row) return std::nullopt;
  return Finish(v1::EPISODE_STATE_FAILED,
                absl::StrFormat("%s at %d stops in a row (%s)", search::UnsearchedReason(why),
                                evidence_.not_searched_in_a_row(), reason),
                search::UnsearchedReason(why));
}

double EpisodeRunner::MissedShareAtStop() const {
  double here = 0, missed = 0;
  for (const Instance& inst : instances_) {
    if (inst.object.waypoint_id != stop_.visit.waypoint_id) continue;
    here += inst.probability;
    if (std::count(stop_.missed_ids.begin(), stop_.missed_ids.end(), inst.object.id))
      missed += inst.probability;
  }
  return here > 0 ? missed / here : 0.0;
}

void EpisodeRunner::CloseStop() {
  if (config_.update_memory && stop_.observations.frames() > 0) {
    absl::StatusOr<MemoryChanges> changed = deps_.memory->ApplyStop(
        stop_.observations, stop_.visit.waypoint_id, absl::Now(), config_.memory_policy);
    if (changed.ok()) {
      v1::MemoryChanges* out = stop_.record.mutable_memory();
      out->set_refreshed(changed->refreshed);
      out->set_added(changed->added);
      out->set_moved(changed->moved);
      out->set_missed(changed->missed);
      out->set_gone(changed->gone);
      stop_.missed_ids.insert(stop_.missed_ids.end(), changed->missed_ids.begin(),
                              changed->missed_ids.end());
    } else {
      // The search goes on from the memory it read; only this stop's update is lost.
      log::Warning("a stop's looks could not update the memory",
                   {{"waypoint", stop_.visit.waypoint_id}, {"error", changed.status()}});
    }
  }
  stop_.observations = StopObservations(config_.visibility);
  stop_.record.set_distance_walked(Walked());
  stop_.record.set_seconds(SecondsSince(stop_.started));
  *episode_.add_stops() = stop_.record;
  rejections_at_stop_ = 0;
}

EpisodeRunner::Step EpisodeRunner::ScanStop() {
  const search::Visit& visit = stop_.visit;
  view_.looking_at.clear();
  ScanRequest scan;
  scan.target_label = Target();
  scan.min_confidence = MinConfidenceFor(config_, episode_.request());
  scan.crop_jpeg_max_bytes = config_.found_image_max_bytes;
  scan.looks = spec_.looks;
  scan.from_waypoint = visit.from_waypoint;
  scan.side_views = visit.side_views;
  scan.look_around = visit.look_around;
  scan.rejected = rejected_.NotCheckedAt(config_.confirmation, visit.index);
  scan.confirmation = config_.confirmation;
  scan.observe_memory = config_.update_memory;
  scan.visibility = config_.visibility;
  if (scan.observe_memory) {
    // What the memory holds now: an object this search's looks re-anchored is judged where it
    // now is, not where the episode first read it (looked at there again, it would be missed).
    absl::StatusOr<std::vector<RememberedPlace>> now =
        RememberedPlaces(*deps_.memory, config_.memory_policy);
    if (now.ok()) {
      scan.memory = *std::move(now);
    } else {
      for (const Instance& inst : instances_) {
        if (inst.object.id > 0)
          scan.memory.push_back(
              {inst.object.id, inst.object.label, inst.object.position, inst.object.camera_pose.t});
      }
    }
  }
  for (const Instance& inst : instances_) {
    if (visit.look_around) scan.remembered.push_back(inst.object.position);
    if (inst.object.waypoint_id != visit.waypoint_id) continue;
    view_.looking_at.push_back(&inst.object);
    scan.objects.push_back(inst.object.position);
    if (std::count(visit.side_view_labels.begin(), visit.side_view_labels.end(), inst.object.label))
      scan.side_view_objects.push_back(inst.object.position);
  }
  Emit(v1::EPISODE_STATE_SCANNING,
       absl::StrCat("looking for the ", Target(), " at ", visit.waypoint_id,
                    visit.look_around      ? " all round"
                    : visit.from_waypoint ? ""
                                          : " from beside the remembered objects"));
  const absl::Time looks_started = absl::Now();
  ScanOutcome seen =
      orchestrator::ScanStop(*deps_.robot, *deps_.perception, scan, cancelled_, &stop_.record);
  stop_.observations.Merge(seen.observations);
  if (seen.found.has_value() && config_.confirmation.enabled) {
    const v1::Detection candidate = *seen.found;
    const v1::Point3& at = candidate.position_map();
    Emit(v1::EPISODE_STATE_SCANNING,
         absl::StrFormat("the %s may be at (%.2f, %.2f): looking again from closer", Target(),
                         at.x(), at.y()));
    ConfirmOutcome again = ConfirmDetection(*deps_.robot, *deps_.perception, scan, candidate,
                                            seen.found_view, cancelled_);
    if (!again.robot_stopped.ok()) {
      seen.found.reset();
      seen.robot_stopped = again.robot_stopped;
    } else if (again.confirmed.has_value()) {
      seen.found = std::move(again.confirmed);
      seen.found_view = std::move(again.view);
    } else if (again.frames_read == 0) {
      // Nothing could be checked: the candidate stands, and the episode says it was not checked.
      episode_.set_degraded(true);
      episode_.set_degraded_reason(absl::StrCat("the find could not be confirmed: ", again.why_not));
    } else {
      rejected_.Reject(config_.confirmation, {at.x(), at.y(), at.z()}, visit.index);
      episode_.set_unconfirmed_finds(episode_.unconfirmed_finds() + 1);
      v1::Detection* kept = stop_.record.add_unconfirmed();
      *kept = candidate;
      kept->clear_crop_jpeg();
      kept->clear_context_jpeg();
      Emit(v1::EPISODE_STATE_SCANNING,
           absl::StrFormat("not the %s: %s; searching on", Target(), again.why_not));
      // The scan stopped at the candidate: the rest of the stop is looked at again, without it.
      if (++rejections_at_stop_ <= config_.confirmation.max_rejections_per_stop)
        return Step::kScan;
      seen.found.reset();
    }
  }
  const double look_seconds = SecondsSince(looks_started);
  stop_.record.set_found(seen.found.has_value());
  if (!seen.found.has_value() && !seen.robot_stopped.ok()) {
    // Not searched: the robot stopped looking.
    stop_.record.set_skipped(true);
    stop_.record.set_skip_reason(std::string(seen.robot_stopped.message()));
    CloseStop();
    return *EndIfRobotStopped(seen.robot_stopped);
  }
  if (!seen.found.has_value()) {
    // Not searched either: the camera took no image, or nothing read what it saw.
    std::optional<search::Unsearched> unsearched;
    std::string why;
    if (seen.views > 0 && seen.images == 0) {
      unsearched = RobotUnreachable(seen.view_error) ? search::Unsearched::kRobotUnreachable
                                                     : search::Unsearched::kNoImage;
      why = absl::StrCat(search::UnsearchedReason(*unsearched), ": no image at ", visit.waypoint_id,
                         " (", seen.view_error.message(), ")");
    } else if (seen.perception_unanswered) {
      unsearched = search::Unsearched::kNotRead;
      why = absl::StrCat("perception unavailable (", stop_.record.skip_reason(), ")");
    }
    if (unsearched.has_value()) {
      episode_.set_degraded(true);
      episode_.set_degraded_reason(absl::StrCat(search::UnsearchedReason(*unsearched), ": ",
                                                visit.waypoint_id, " was not searched"));
      if (std::optional<Step> end = SkipStop(*unsearched, why)) return *end;
      Emit(v1::EPISODE_STATE_SCANNING,
           absl::StrCat("could not look for the ", Target(), " at ", visit.waypoint_id, ": ",
                        stop_.record.skip_reason(), "; the stop does not count as searched"),
           [&](v1::EpisodeEvent* e) { *e->mutable_stop() = stop_.record; });
      return Step::kNavigate;
    }
  }
  const bool views_lost = seen.images < seen.views || seen.images_read < seen.images;
  if (views_lost && !seen.found.has_value()) {
    episode_.set_degraded(true);
    if (episode_.degraded_reason().empty())
      episode_.set_degraded_reason(absl::StrCat("some looks failed (first at ", visit.waypoint_id,
                                                ": ", stop_.record.skip_reason(), ")"));
  }
  evidence_.Searched(visit.waypoint_id, views_lost);
  priced_looks_s_ += search::VisitSeconds(costs_, visit);
  // A scan that found the target stopped early: it says nothing of what a whole scan takes.
  if (!seen.found.has_value())
    times_seen_.AddScan(search::VisitWork(costs_, visit), look_seconds, spec_.time.walk_speed_mps);
  CloseStop();
  view_.current_unsearched = false;
  if (seen.found.has_value()) return Found(*std::move(seen.found), std::move(seen.found_view));
  policy_->NeighboursMissing(visit.waypoint_id, MissedShareAtStop());
  if (absl::Status s = policy_->SearchedInVain(visit); !s.ok())
    return Failed(absl::StrCat("planning failed: ", s.message()));
  progress_ = policy_->progress();
  Emit(v1::EPISODE_STATE_SCANNING, absl::StrCat("no ", Target(), " at ", visit.waypoint_id),
       [&](v1::EpisodeEvent* e) {
         *e->mutable_stop() = stop_.record;
         *e->mutable_detections() = stop_.record.detections();
       });
  view_.looking_at.clear();
  return Step::kNavigate;
}

EpisodeRunner::Step EpisodeRunner::Found(v1::Detection detection, v1::DetectRequest view) {
  const std::string& waypoint = stop_.visit.waypoint_id;
  const geometry::Vec3 position = {detection.position_map().x(), detection.position_map().y(),
                                   detection.position_map().z()};
  found_ = Find{std::move(detection), std::move(view), waypoint, position};
  found_at_ = absl::Now();
  progress_ = policy_->progress();
  const v1::Detection& d = found_->detection;
  episode_.set_found_image(d.crop_jpeg());
  episode_.set_found_context_image(d.context_jpeg());
  Emit(v1::EPISODE_STATE_SCANNING,
       absl::StrFormat("found the %s at %s (confidence %.2f)", Target(), waypoint, d.confidence()),
       [&](v1::EpisodeEvent* e) {
         *e->mutable_stop() = stop_.record;
         *e->mutable_detections() = stop_.record.detections();
         // The one event that carries the picture: the tablet shows it at once.
         e->set_found_image(d.crop_jpeg());
         e->set_found_context_image(d.context_jpeg());
       });
  view_.looking_at.clear();
  episode_.set_found(true);
  episode_.set_found_waypoint_id(waypoint);
  *episode_.mutable_found_position() = d.position_map();
  (void)deps_.memory->RecordFound({Target(), waypoint, found_->position, absl::Now()});
  outcome_ = absl::StrFormat("found the %s at %s", Target(), waypoint);
  if (Wanted(&v1::FindObjectRequest::has_approach, &v1::FindObjectRequest::approach))
    return Step::kApproach;
  return Step::kReturn;
}

EpisodeRunner::Step EpisodeRunner::Approach() {
  const geometry::Vec3& target = found_->position;
  Emit(v1::EPISODE_STATE_APPROACHING,
       absl::StrFormat("walking up to the %s at (%.2f, %.2f)", Target(), target.x, target.y));
  if (absl::Status s = deps_.robot->WalkUpTo(target, config_.approach_standoff_m); !s.ok()) {
    if (std::optional<Step> end = EndIfRobotStopped(s)) return *end;
    return Finish(v1::EPISODE_STATE_FAILED,
                  absl::StrCat(outcome_, ", but could not walk up to it: ", s.message()),
                  absl::StrCat("approach failed: ", s.message()));
  }
  if (Wanted(&v1::FindObjectRequest::has_grasp, &v1::FindObjectRequest::grasp)) return Step::kGrasp;
  return Step::kReturn;
}

EpisodeRunner::Step EpisodeRunner::GraspTarget() {
  Emit(v1::EPISODE_STATE_GRASPING, absl::StrCat("grasping the ", Target()));
  const GraspOutcome grasp = orchestrator::GraspTarget(
      *deps_.robot, *deps_.perception,
      {Target(), found_->position, found_->view, config_.found_image_max_bytes});
  if (std::optional<Step> end = EndIfRobotStopped(grasp.robot_error)) return *end;
  episode_.set_grasped(grasp.grasped);
  if (!grasp.failed_grasp_image.empty()) episode_.set_grasp_image(grasp.failed_grasp_image);
  // A failed grasp does not fail the search (as in the paper): the target was found.
  Emit(v1::EPISODE_STATE_GRASPING, grasp.note);
  outcome_ = absl::StrCat(outcome_, "; ", grasp.note);
  return Step::kReturn;
}

EpisodeRunner::Step EpisodeRunner::ReturnToStart() {
  if (Wanted(&v1::FindObjectRequest::has_approach, &v1::FindObjectRequest::approach))
    times_seen_.AddFind(SecondsSince(found_at_));
  returning_ = true;
  if (ReturnWanted()) {
    view_.current = episode_.start_waypoint_id();
    view_.route_ahead = distances_.Route(here_, view_.current);
    Emit(v1::EPISODE_STATE_RETURNING, absl::StrCat("returning to ", episode_.start_waypoint_id()));
    if (absl::Status s = WalkTo(episode_.start_waypoint_id()); !s.ok()) {
      if (std::optional<Step> end = EndIfRobotStopped(s)) return *end;
      return Finish(v1::EPISODE_STATE_FAILED,
                    absl::StrCat(outcome_, ", but could not return: ", s.message()),
                    absl::StrCat("return failed: ", s.message()));
    }
  }
  if (episode_.grasped() &&
      Wanted(&v1::FindObjectRequest::has_release, &v1::FindObjectRequest::release)) {
    Emit(v1::EPISODE_STATE_RETURNING, absl::StrCat("putting the ", Target(), " down"));
    if (absl::Status s = deps_.robot->PutDown(); !s.ok()) {
      if (std::optional<Step> end = EndIfRobotStopped(s)) return *end;
      // Found and brought back: the search succeeded; the worker takes it from the hand.
      outcome_ = absl::StrCat(outcome_, "; could not put it down: ", s.message());
    } else {
      episode_.set_released(true);
      outcome_ = absl::StrCat(outcome_, "; put it down");
    }
  }
  progress_ = 1.0;
  return Finish(v1::EPISODE_STATE_SUCCEEDED,
                absl::StrFormat("%s; %.1f m walked", outcome_, Walked()));
}

EpisodeRunner::Step EpisodeRunner::Handle(Step step) {
  switch (step) {
    case Step::kReason: return Reason();
    case Step::kPlan: return Plan();
    case Step::kNavigate: return Navigate();
    case Step::kScan: return ScanStop();
    case Step::kApproach: return Approach();
    case Step::kGrasp: return GraspTarget();
    case Step::kReturn: return ReturnToStart();
    case Step::kDone: break;
  }
  return Step::kDone;
}

v1::Episode EpisodeRunner::Run(v1::Episode episode) {
  episode_ = std::move(episode);
  start_distance_ = deps_.robot->distance_walked();
  deps_.robot->AllowRecoveries(1);
  v1::FindObjectRequest& req = *episode_.mutable_request();
  if (req.method().empty()) req.set_method(planning::kDefaultObjective);
  spec_ = SpecFor(config_, req);
  UseLearnedTimeModel();
  started_ = absl::Now();
  if (config_.update_memory) {
    if (absl::Status s = deps_.memory->BeginSession(started_); !s.ok()) {
      // Without it a thing seen moved is merged only once its old place is found empty twice.
      log::Warning("the memory could not mark the episode's looks", {{"error", s}});
    }
  }
  Step step = Step::kReason;
  while (step != Step::kDone) {
    if (cancelled_.load()) {
      Finish(v1::EPISODE_STATE_CANCELLED, "cancelled: the robot stopped");
      break;
    }
    step = Handle(step);
  }
  return episode_;
}

}  // namespace losae::orchestrator
