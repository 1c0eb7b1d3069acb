#include "services/orchestrator/core/episode_runner.h"

#include <cmath>
#include <future>
#include <memory>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "google/protobuf/util/time_util.h"

namespace losae::orchestrator {
namespace {

using google::protobuf::util::TimeUtil;

bool IsEstop(const absl::Status& s) { return absl::StrContains(s.message(), "estop"); }
bool IsLeaseLoss(const absl::Status& s) { return absl::StrContains(s.message(), "lease"); }

}  // namespace

bool ObjectiveWeighsRevisits(const std::string& method) { return method == "expected_distance"; }

bool IsSideViewPolicy(const std::string& policy) {
  return policy == "second_pass" || policy == "every_stop" || policy == "never";
}

std::vector<std::string> MethodNames() {
  return {"losae", "expected_distance", "room_search", "hottest_object", "hottest_waypoint"};
}

absl::Status EpisodeConfig::Validate() const {
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return absl::InvalidArgumentError("min_confidence must be in [0, 1]");
  if (!(stop_mass > 0 && stop_mass <= 1))
    return absl::InvalidArgumentError("stop_mass must be in (0, 1]");
  if (!(miss_rate >= 0 && miss_rate < 1))
    return absl::InvalidArgumentError("miss_rate must be in [0, 1)");
  if (!(approach_standoff_m > 0 && approach_standoff_m < 0.5)) {
    return absl::InvalidArgumentError(
        "approach_standoff_m must be in (0, 0.5): the target counts as reached within 0.5 m");
  }
  if (!(found_prior_weight >= 0 && found_prior_weight < 1))
    return absl::InvalidArgumentError("found_prior_weight must be in [0, 1)");
  if (plan_budget_ms < 0) return absl::InvalidArgumentError("plan_budget_ms must be >= 0");
  if (!(side_view_distance_m >= 0))
    return absl::InvalidArgumentError("side_view_distance_m must be >= 0 (0: no side views)");
  if (!IsSideViewPolicy(side_views)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "side_views must be second_pass, every_stop or never, not \"", side_views, "\""));
  }
  if (found_prior_half_life <= absl::ZeroDuration())
    return absl::InvalidArgumentError("found_prior_half_life must be positive");
  return absl::OkStatus();
}

void EpisodeRunner::Emit(v1::EpisodeState state, const std::string& message,
                         const std::function<void(v1::EpisodeEvent*)>& details) {
  v1::EpisodeEvent* event = episode_.add_events();
  event->set_episode_id(episode_.id());
  event->set_state(state);
  event->set_message(message);
  *event->mutable_time() = TimeUtil::GetCurrentTime();
  event->set_progress(std::min(1.0, progress_));
  event->set_distance_walked(Walked());
  event->set_stop_index(stop_index_);
  event->set_stop_count(stop_count_);
  if (details) details(event);
  episode_.set_state(state);
  episode_.set_distance_walked(Walked());
  publish_(episode_);
}

v1::Episode EpisodeRunner::Finish(v1::EpisodeState state, const std::string& message,
                                  const std::string& reason) {
  (void)deps_.robot->Stow();
  *episode_.mutable_finished() = TimeUtil::GetCurrentTime();
  episode_.set_failure_reason(reason);
  Emit(state, message, [&](v1::EpisodeEvent* e) { e->set_failure_reason(reason); });
  return episode_;
}

bool EpisodeRunner::Reason(const std::vector<MemoryObject>& objects) {
  const std::string& target = episode_.request().target_label();
  std::vector<std::string> labels;
  std::map<std::string, int> instances_of;
  for (const MemoryObject& o : objects) {
    if (instances_of[o.label]++ == 0) labels.push_back(o.label);
  }
  Emit(v1::EPISODE_STATE_REASONING, absl::StrCat("asking where a ", target, " would be, among ",
                                                 labels.size(), " kinds of remembered objects"));
  v1::ScoreObjectsRequest request;
  request.set_target_label(target);
  for (const std::string& l : labels) request.add_seen_labels(l);
  absl::StatusOr<v1::ScoreObjectsResponse> scores = deps_.reasoning->ScoreObjects(request);
  std::map<std::string, v1::ScoredObject> by_label;
  if (scores.ok()) {
    for (const v1::ScoredObject& s : scores->scores()) by_label[s.label()] = s;
    if (scores->degraded()) {
      episode_.set_degraded(true);
      episode_.set_degraded_reason(scores->degraded_reason());
    }
  } else if (scores.status().code() == absl::StatusCode::kInvalidArgument) {
    return false;  // the caller reports it
  } else {
    // No reasoning: every kind of object equally likely, i.e. planning by distance alone.
    episode_.set_degraded(true);
    episode_.set_degraded_reason(absl::StrCat("reasoning unavailable (", scores.status().message(),
                                              "); uniform probabilities"));
    for (const std::string& l : labels) {
      v1::ScoredObject s;
      s.set_label(l);
      s.set_probability(1.0 / static_cast<double>(labels.size()));
      by_label[l] = s;
    }
  }
  double prior = 0;
  absl::StatusOr<std::optional<FoundRecord>> last = deps_.memory->LastFound(target);
  if (last.ok() && last->has_value()) {
    const double half_lives = (absl::Now() - (*last)->time) / config_.found_prior_half_life;
    prior = config_.found_prior_weight * std::pow(0.5, half_lives);
  }
  instances_.clear();
  for (const MemoryObject& o : objects) {
    const double p = by_label.count(o.label) ? by_label[o.label].probability() : 0.0;
    instances_.push_back({o, (1 - prior) * p / instances_of[o.label]});
  }
  if (prior > 1e-3) {
    MemoryObject where;
    where.label = absl::StrCat(target, " (where last found)");
    where.waypoint_id = (*last)->waypoint_id;
    where.position = (*last)->position;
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
  std::vector<std::pair<double, std::string>> top;
  for (const auto& [label, s] : by_label) top.push_back({s.probability(), label});
  std::sort(top.rbegin(), top.rend());
  std::vector<std::string> best;
  for (size_t i = 0; i < top.size() && i < 3; ++i)
    best.push_back(absl::StrFormat("%s %.2f", top[i].second, top[i].first));
  Emit(v1::EPISODE_STATE_REASONING,
       absl::StrCat("most likely near: ", absl::StrJoin(best, ", "),
                    prior > 1e-3 ? absl::StrFormat("; last found at %s (weight %.2f)",
                                                   (*last)->waypoint_id, prior)
                                 : "",
                    episode_.degraded() ? " [degraded]" : ""),
       [&](v1::EpisodeEvent* e) { *e->mutable_distribution() = episode_.distribution(); });
  return true;
}

bool EpisodeRunner::Plan(const std::string& from, const std::map<std::string, double>& belief) {
  const v1::FindObjectRequest& req = episode_.request();
  v1::PlanSearchRequest request;
  *request.mutable_graph() = deps_.robot->graph_proto();
  request.set_start_waypoint_id(from);
  request.set_objective(req.method());
  request.set_solver(req.solver().empty() ? "auto" : req.solver());
  // The planner orders every stop; the give-up rule is applied here as stops are visited.
  request.mutable_params()->set_stop_mass(1.0);
  request.mutable_params()->set_time_budget_ms(config_.plan_budget_ms);
  std::map<std::string, double> original;
  for (const Instance& inst : instances_) original[inst.object.waypoint_id] += inst.probability;
  std::set<std::string> labels;
  for (const Instance& inst : instances_) {
    auto b = belief.find(inst.object.waypoint_id);
    if (b == belief.end() || original[inst.object.waypoint_id] <= 0) continue;
    v1::ScoredObject* o = request.add_objects();
    o->set_label(inst.object.label);
    o->set_waypoint_id(inst.object.waypoint_id);
    o->set_probability(inst.probability * b->second / original[inst.object.waypoint_id]);
    labels.insert(inst.object.label);
  }
  if (req.method() == "room_search") {
    v1::ScoreRoomsRequest rooms;
    rooms.set_target_label(req.target_label());
    for (const auto& [room, members] : deps_.robot->rooms()) rooms.add_room_names(room);
    absl::StatusOr<v1::ScoreRoomsResponse> room_scores = deps_.reasoning->ScoreRooms(rooms);
    v1::SimilarityRequest similarity;
    similarity.set_target_label(req.target_label());
    for (const std::string& l : labels) similarity.add_labels(l);
    absl::StatusOr<v1::SimilarityResponse> similar = deps_.reasoning->Similarity(similarity);
    if (!room_scores.ok() || !similar.ok()) {
      episode_.set_degraded(true);
      episode_.set_degraded_reason(
          "room search without reasoning: rooms and similarities unavailable");
    }
    if (room_scores.ok()) {
      for (const v1::RoomScore& r : room_scores->scores()) {
        v1::RoomProbability* out = request.add_rooms();
        out->set_name(r.room());
        out->set_probability(r.probability());
      }
    }
    std::map<std::string, double> by_label;
    if (similar.ok()) {
      for (const v1::LabelSimilarity& s : similar->similarities())
        by_label[s.label()] = s.similarity();
    }
    std::map<std::string, double> by_waypoint;
    for (const v1::ScoredObject& o : request.objects()) {
      by_waypoint[o.waypoint_id()] = std::max(by_waypoint[o.waypoint_id()], by_label[o.label()]);
    }
    for (const auto& [w, s] : by_waypoint) {
      v1::WaypointSimilarity* out = request.add_similarity();
      out->set_waypoint_id(w);
      out->set_similarity(s);
    }
  }
  absl::StatusOr<v1::PlanSearchResponse> plan = deps_.planning->PlanSearch(request);
  if (!plan.ok()) {
    Finish(v1::EPISODE_STATE_FAILED, absl::StrCat("planning failed: ", plan.status().message()),
           absl::StrCat("planning failed: ", plan.status().message()));
    return false;
  }
  plan_ = *std::move(plan);
  *episode_.add_plans() = plan_;
  stop_count_ = stop_index_ + plan_.stops_size();
  std::vector<std::string> route;
  for (const v1::PlannedStop& s : plan_.stops()) route.push_back(s.waypoint_id());
  Emit(
      v1::EPISODE_STATE_PLANNING,
      absl::StrFormat(
          "%s plan from %s: %d stops (%s), %.1f m in all", req.method(), from, plan_.stops_size(),
          absl::StrJoin(route, " → "),
          plan_.stops_size() > 0 ? plan_.stops(plan_.stops_size() - 1).cumulative_distance() : 0.0),
      [&](v1::EpisodeEvent* e) { *e->mutable_plan() = plan_; });
  return true;
}

namespace {

// Keeps one detection in flight while the robot aims and captures the next frame: the capture
// (robot) and the detection (perception) of consecutive frames overlap instead of taking turns.
class DetectionPipeline {
 public:
  DetectionPipeline(PerceptionClient* perception, v1::StopResult* result)
      : perception_(perception), result_(result) {}
  DetectionPipeline(const DetectionPipeline&) = delete;
  DetectionPipeline& operator=(const DetectionPipeline&) = delete;
  ~DetectionPipeline() {
    if (pending_.valid()) pending_.wait();
  }

  // Starts detecting `capture`; returns the previous frame's target detection, if it had one (the
  // new frame is then left unread).
  std::optional<v1::Detection> Submit(v1::DetectRequest capture, v1::DetectRequest* found_view) {
    std::optional<v1::Detection> previous = Drain(found_view);
    if (previous) return previous;
    pending_capture_ = std::make_unique<v1::DetectRequest>(std::move(capture));
    pending_ = std::async(std::launch::async,
                          [perception = perception_, request = pending_capture_.get()] {
                            return perception->Detect(*request);
                          });
    return std::nullopt;
  }

  // Waits for the frame in flight: its target detection with a position, if any.
  std::optional<v1::Detection> Drain(v1::DetectRequest* found_view) {
    if (!pending_.valid()) return std::nullopt;
    absl::StatusOr<v1::DetectResponse> detected = pending_.get();
    if (!detected.ok()) {
      result_->set_skip_reason(absl::StrCat("detection failed: ", detected.status().message()));
      return std::nullopt;
    }
    for (const v1::Detection& d : detected->detections()) {
      *result_->add_detections() = d;
      if (d.has_position()) {
        *found_view = std::move(*pending_capture_);
        return d;
      }
    }
    return std::nullopt;
  }

 private:
  PerceptionClient* perception_;
  v1::StopResult* result_;
  std::unique_ptr<v1::DetectRequest> pending_capture_;
  std::future<absl::StatusOr<v1::DetectResponse>> pending_;
};

}  // namespace

std::optional<v1::Detection> EpisodeRunner::Scan(const std::string& waypoint, ScanMode mode,
                                                 v1::StopResult* result,
                                                 v1::DetectRequest* capture_out) {
  const v1::FindObjectRequest& req = episode_.request();
  const double min_confidence =
      req.has_min_confidence() ? req.min_confidence() : config_.min_confidence;
  DetectionPipeline pipeline(deps_.perception, result);
  // Looks at `object` (and around it); returns the target's detection with a position once one of
  // the frames so far shows it. The last frame may still be in flight.
  auto look = [&](const geometry::Vec3& object) -> std::optional<v1::Detection> {
    for (double offset : config_.scan_yaw_offsets) {
      if (cancelled_.load()) return pipeline.Drain(capture_out);
      if (absl::Status s = deps_.robot->LookAt(object, offset); !s.ok()) continue;
      absl::StatusOr<v1::DetectRequest> capture = deps_.robot->Capture();
      if (!capture.ok()) {
        result->set_skip_reason(absl::StrCat("a capture failed: ", capture.status().message()));
        continue;
      }
      capture->set_min_confidence(min_confidence);
      capture->add_labels(req.target_label());
      if (std::optional<v1::Detection> d = pipeline.Submit(*std::move(capture), capture_out)) {
        return d;
      }
    }
    return std::nullopt;
  };
  std::vector<geometry::Vec3> here;
  for (const Instance& inst : instances_) {
    if (inst.object.waypoint_id == waypoint) here.push_back(inst.object.position);
  }
  if (mode.from_waypoint) {
    for (const geometry::Vec3& object : here) {
      if (std::optional<v1::Detection> d = look(object)) return d;
    }
    // Every frame is read before the robot walks anywhere: the target may be in the last one.
    if (std::optional<v1::Detection> d = pipeline.Drain(capture_out)) return d;
  }
  if (!mode.side_views || config_.side_view_distance_m <= 0) return std::nullopt;
  // Not in sight from the waypoint: the remembered object itself may hide it. Look again from the
  // side, a step off the line of sight.
  for (const geometry::Vec3& object : here) {
    absl::StatusOr<geometry::Vec3> from = deps_.robot->Position();
    if (!from.ok() || cancelled_.load()) break;
    const double away = std::atan2(from->y - object.y, from->x - object.x);
    for (double side : {config_.side_view_angle, -config_.side_view_angle}) {
      const double a = away + side;
      const geometry::Vec3 viewpoint = {object.x + config_.side_view_distance_m * std::cos(a),
                                        object.y + config_.side_view_distance_m * std::sin(a), 0};
      if (!deps_.robot->WalkNear(viewpoint, 0.0).ok()) continue;
      if (std::optional<v1::Detection> d = look(object)) return d;
      if (std::optional<v1::Detection> d = pipeline.Drain(capture_out)) return d;
    }
  }
  return std::nullopt;
}

v1::Episode EpisodeRunner::Run(v1::Episode episode) {
  episode_ = std::move(episode);
  start_distance_ = deps_.robot->distance_walked();
  v1::FindObjectRequest& req = *episode_.mutable_request();
  if (req.method().empty()) req.set_method("losae");
  const double stop_mass = req.has_stop_mass() ? req.stop_mass() : config_.stop_mass;
  const std::string& target = req.target_label();

  absl::StatusOr<std::string> start = deps_.robot->CurrentWaypoint();
  if (!start.ok())
    return Finish(v1::EPISODE_STATE_FAILED, "the robot cannot say where it is",
                  std::string(start.status().message()));
  episode_.set_start_waypoint_id(*start);
  absl::StatusOr<std::vector<MemoryObject>> objects = deps_.memory->List();
  if (!objects.ok() || objects->empty()) {
    return Finish(v1::EPISODE_STATE_FAILED, "the object memory is empty: explore first",
                  "empty memory");
  }
  if (!Reason(*objects)) {
    return Finish(v1::EPISODE_STATE_FAILED, "reasoning refused the request",
                  "reasoning refused the request");
  }
  std::map<std::string, double> original;  // waypoint → its share of the probability
  for (const Instance& inst : instances_) original[inst.object.waypoint_id] += inst.probability;
  std::map<std::string, double> belief = original;
  if (!Plan(*start, belief)) return episode_;

  std::set<std::string> visited;
  std::optional<v1::Detection> found;
  v1::DetectRequest found_view;
  std::string found_waypoint;
  int next = 0;
  // Side views cost a walk round every remembered object (metres per stop), so by default every
  // stop is first searched from its waypoint and the side views wait for a second pass over the
  // stops searched in vain: a target in plain sight is found at the first pass's price.
  const std::string& side_views = req.side_views().empty() ? config_.side_views : req.side_views();
  ScanMode mode;
  mode.side_views = side_views == "every_stop";
  bool second_pass_left = side_views == "second_pass" && config_.side_view_distance_m > 0;
  bool gave_up = false;
  std::string here = *start;
  // Re-planning may send the robot back to a stop it searched (what the detector might have missed
  // there), and the second pass visits stops again; this bounds the episode all the same.
  const int max_stops = 4 * static_cast<int>(original.size()) + 1;
  for (;;) {
    while (next < plan_.stops_size() && stop_index_ < max_stops) {
      const v1::PlannedStop stop = plan_.stops(next++);
      const std::string waypoint = stop.waypoint_id();
      if (!req.replan() && visited.count(waypoint)) continue;
      if (cancelled_.load())
        return Finish(v1::EPISODE_STATE_CANCELLED, "cancelled: the robot stopped");
      ++stop_index_;
      const absl::Time stop_started = absl::Now();
      v1::StopResult result;
      // The odometer and the clock when the stop is over, skipped or searched.
      auto close_stop = [&] {
        result.set_distance_walked(Walked());
        result.set_seconds(absl::ToDoubleSeconds(absl::Now() - stop_started));
      };
      result.set_index(stop_index_);
      result.set_waypoint_id(waypoint);
      result.set_probability(original[waypoint]);
      Emit(v1::EPISODE_STATE_NAVIGATING,
           absl::StrFormat("to stop %d of %d: %s (p = %.2f)", stop_index_, stop_count_, waypoint,
                           original[waypoint]));
      absl::Status moved = deps_.robot->NavigateTo(waypoint);
      if (!moved.ok() && IsLeaseLoss(moved)) {
        // Take the lease again once; a robot someone else has taken over is not ours to drive.
        if (absl::Status again = deps_.robot->robot().Connect(); again.ok())
          moved = deps_.robot->NavigateTo(waypoint);
        if (!moved.ok()) {
          return Finish(v1::EPISODE_STATE_FAILED, absl::StrCat("lease lost: ", moved.message()),
                        absl::StrCat("lease lost: ", moved.message()));
        }
      }
      if (!moved.ok()) {
        if (IsEstop(moved)) {
          return Finish(v1::EPISODE_STATE_FAILED, absl::StrCat("estop: ", moved.message()),
                        "estop");
        }
        result.set_skipped(true);
        result.set_skip_reason(absl::StrCat("navigation failed twice: ", moved.message()));
        close_stop();
        *episode_.add_stops() = result;
        Emit(v1::EPISODE_STATE_NAVIGATING,
             absl::StrCat("skipped ", waypoint, ": ", result.skip_reason()),
             [&](v1::EpisodeEvent* e) { *e->mutable_stop() = result; });
        continue;
      }
      here = waypoint;
      Emit(v1::EPISODE_STATE_SCANNING,
           absl::StrCat("looking for the ", target, " at ", waypoint,
                        mode.from_waypoint ? "" : " from beside the remembered objects"));
      found = Scan(waypoint, mode, &result, &found_view);
      if (visited.insert(waypoint).second) progress_ += original[waypoint];
      result.set_found(found.has_value());
      close_stop();
      *episode_.add_stops() = result;
      Emit(v1::EPISODE_STATE_SCANNING,
           found.has_value() ? absl::StrFormat("found the %s at %s (confidence %.2f)", target,
                                               waypoint, found->confidence())
                             : absl::StrCat("no ", target, " at ", waypoint),
           [&](v1::EpisodeEvent* e) {
             *e->mutable_stop() = result;
             *e->mutable_detections() = result.detections();
           });
      if (found.has_value()) {
        found_waypoint = waypoint;
        break;
      }
      if (progress_ >= stop_mass - 1e-12) {
        gave_up = true;
        break;
      }
      if (req.replan()) {
        // The target was not seen here: this stop keeps only the chance that the detector missed
        // it, the belief is renormalised, and the rest is planned again from here.
        belief[waypoint] *= config_.miss_rate;
        double total = 0;
        for (const auto& [w, b] : belief) total += b;
        std::map<std::string, double> remaining;
        for (const auto& [w, b] : belief) {
          if (w != waypoint && b > 1e-9 && total > 0) remaining[w] = b / total;
        }
        // eq. 3 and the ordering baselines visit every stop of a plan whatever its probability, so
        // a searched stop holding only the miss chance would be walked back to whenever it is near
        // (measured: losae+replan went back and forth between neighbours for 70 stops). Those
        // objectives search again only once every stop has been searched; expected_distance weighs
        // a stop by its probability and keeps revisits in the plan.
        if (!ObjectiveWeighsRevisits(req.method())) {
          std::map<std::string, double> unsearched;
          for (const auto& [w, b] : remaining) {
            if (!visited.count(w)) unsearched[w] = b;
          }
          if (!unsearched.empty()) remaining = std::move(unsearched);
        }
        if (remaining.empty()) break;
        if (!Plan(waypoint, remaining)) return episode_;
        next = 0;
      }
    }
    if (found.has_value() || cancelled_.load() || !second_pass_left || stop_index_ >= max_stops) {
      break;
    }
    // The second pass: the stops searched in vain, again, with side views only (their waypoint
    // looks are done), planned from here with their first probabilities; the give-up rule anew.
    second_pass_left = false;
    mode.from_waypoint = false;
    mode.side_views = true;
    std::map<std::string, double> again;
    for (const std::string& w : visited) again[w] = original[w];
    double again_total = 0;
    for (const auto& [w, p] : again) again_total += p;
    if (again.empty() || again_total <= 0) break;
    for (auto& [w, p] : again) p /= again_total;
    progress_ = 0;
    gave_up = false;
    visited.clear();
    belief = again;
    original = again;
    Emit(v1::EPISODE_STATE_PLANNING,
         absl::StrFormat("not seen from the waypoints: searching %d stops again from beside the "
                         "remembered objects",
                         static_cast<int>(again.size())));
    if (!Plan(here, again)) return episode_;
    next = 0;
  }
  if (!found.has_value()) {
    if (cancelled_.load())
      return Finish(v1::EPISODE_STATE_CANCELLED, "cancelled: the robot stopped");
    if (gave_up) {
      return Finish(
          v1::EPISODE_STATE_NOT_FOUND,
          absl::StrFormat(
              "not found: the stops searched held %.0f%% of the probability (give up at %.0f%%)",
              100 * progress_, 100 * stop_mass));
    }
    return Finish(v1::EPISODE_STATE_NOT_FOUND,
                  absl::StrCat("not found: every stop was searched (", stop_index_, " stops)"));
  }

  const geometry::Vec3 position = {found->position_map().x(), found->position_map().y(),
                                   found->position_map().z()};
  episode_.set_found(true);
  episode_.set_found_waypoint_id(found_waypoint);
  *episode_.mutable_found_position() = found->position_map();
  (void)deps_.memory->RecordFound({target, found_waypoint, position, absl::Now()});
  std::string outcome = absl::StrFormat("found the %s at %s", target, found_waypoint);

  if (!req.has_approach() || req.approach()) {
    if (cancelled_.load())
      return Finish(v1::EPISODE_STATE_CANCELLED, "cancelled: the robot stopped");
    Emit(v1::EPISODE_STATE_APPROACHING,
         absl::StrFormat("walking up to the %s at (%.2f, %.2f)", target, position.x, position.y));
    if (absl::Status s = deps_.robot->WalkNear(position, config_.approach_standoff_m); !s.ok()) {
      if (IsEstop(s))
        return Finish(v1::EPISODE_STATE_FAILED, absl::StrCat("estop: ", s.message()), "estop");
      return Finish(v1::EPISODE_STATE_FAILED,
                    absl::StrCat(outcome, ", but could not walk up to it: ", s.message()),
                    absl::StrCat("approach failed: ", s.message()));
    }
    if (!req.has_grasp() || req.grasp()) {
      if (cancelled_.load())
        return Finish(v1::EPISODE_STATE_CANCELLED, "cancelled: the robot stopped");
      Emit(v1::EPISODE_STATE_GRASPING, absl::StrCat("grasping the ", target));
      std::string grasp_note;
      absl::StatusOr<v1::DetectRequest> view = deps_.robot->LookAt(position, 0, /*close=*/true).ok()
                                                   ? deps_.robot->Capture()
                                                   : absl::StatusOr<v1::DetectRequest>(found_view);
      absl::StatusOr<v1::DetectResponse> again = view.ok() ? [&] {
        v1::DetectRequest r = *view;
        r.add_labels(target);
        r.set_min_confidence(0.5);  // close up and maybe skewed: the target is known to be here
        return deps_.perception->Detect(r);
      }() : absl::StatusOr<v1::DetectResponse>(view.status());
      if (again.ok() && again->detections_size() > 0) {
        v1::SegmentAndGraspRequest g;
        *g.mutable_image() = view->image();
        *g.mutable_depth() = view->depth();
        *g.mutable_intrinsics() = view->intrinsics();
        *g.mutable_camera_pose() = view->camera_pose();
        *g.mutable_box() = again->detections(0).box();
        absl::StatusOr<v1::SegmentAndGraspResponse> grasp = deps_.perception->SegmentAndGrasp(g);
        if (grasp.ok() && grasp->grasp_found()) {
          absl::Status picked =
              deps_.robot->Grasp(grasp->grasp().pixel_x(), grasp->grasp().pixel_y());
          episode_.set_grasped(picked.ok());
          grasp_note =
              picked.ok() ? "grasped" : absl::StrCat("the grasp failed: ", picked.message());
        } else {
          grasp_note =
              absl::StrCat("no grasp: ", grasp.ok() ? grasp->rejection_reason()
                                                    : std::string(grasp.status().message()));
        }
      } else {
        grasp_note = "no grasp: the target was not seen close up";
      }
      // A failed grasp does not fail the search (as in the paper): the target was found.
      Emit(v1::EPISODE_STATE_GRASPING, grasp_note);
      outcome = absl::StrCat(outcome, "; ", grasp_note);
    }
  }
  if (!req.has_return_to_start() || req.return_to_start()) {
    if (cancelled_.load())
      return Finish(v1::EPISODE_STATE_CANCELLED, "cancelled: the robot stopped");
    Emit(v1::EPISODE_STATE_RETURNING, absl::StrCat("returning to ", episode_.start_waypoint_id()));
    if (absl::Status s = deps_.robot->NavigateTo(episode_.start_waypoint_id()); !s.ok()) {
      return Finish(v1::EPISODE_STATE_FAILED,
                    absl::StrCat(outcome, ", but could not return: ", s.message()),
                    absl::StrCat("return failed: ", s.message()));
    }
  }
  progress_ = 1.0;
  return Finish(v1::EPISODE_STATE_SUCCEEDED,
                absl::StrFormat("%s; %.1f m walked", outcome, Walked()));
}

}  // namespace losae::orchestrator
