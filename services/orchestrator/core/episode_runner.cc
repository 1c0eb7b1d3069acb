#include "services/orchestrator/core/episode_runner.h"

#include <cmath>
#include <future>
#include <memory>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "common/search/time_left.h"
#include "common/spot_client/robot_error.h"
#include "google/protobuf/util/time_util.h"
#include "services/orchestrator/core/episode_store.h"
#include "services/orchestrator/core/proto_time.h"
#include "services/planning/core/planner.h"

namespace losae::orchestrator {
namespace {

// The failure reason of an episode the robot cannot go on with, or nullopt when it can: it cannot
// move, or GraphNav no longer knows where it is (no stop can be reached or looked at).
std::optional<std::string> RobotStopReason(const absl::Status& s) {
  const std::optional<spot::RobotError> kind = spot::RobotErrorOf(s);
  if (!kind.has_value()) return std::nullopt;
  if (!spot::StopsAllMotion(*kind) && *kind != spot::RobotError::kNotLocalized) return std::nullopt;
  switch (*kind) {
    case spot::RobotError::kEstopped:
      return "estopped";
    case spot::RobotError::kLeaseLost:
      return "lease lost";
    case spot::RobotError::kNotPowered:
      return "motors off";
    case spot::RobotError::kNotLocalized:
      return "not localized";
    default:
      return std::string(spot::RobotErrorName(*kind));
  }
}

void SetPose(const spot::Pose2& pose, v1::Pose2D* out) {
  out->set_x(pose.x);
  out->set_y(pose.y);
  out->set_yaw(pose.yaw);
}

}  // namespace

std::vector<std::string> MethodNames() { return planning::ObjectiveNames(); }

absl::Status EpisodeConfig::Validate() const {
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return absl::InvalidArgumentError("min_confidence must be in [0, 1]");
  if (!(stop_mass > 0 && stop_mass <= 1))
    return absl::InvalidArgumentError("stop_mass must be in (0, 1]");
  if (!(miss_rate >= 0 && miss_rate < 1))
    return absl::InvalidArgumentError("miss_rate must be in [0, 1)");
  if (perception_outage_stops < 1)
    return absl::InvalidArgumentError("perception_outage_stops must be at least 1");
  if (found_image_max_bytes < 0 || found_image_max_bytes > (1 << 20))
    return absl::InvalidArgumentError("found_image_max_bytes must be within 0..1048576");
  if (!(approach_standoff_m > 0 && approach_standoff_m < 0.5)) {
    return absl::InvalidArgumentError(
        "approach_standoff_m must be in (0, 0.5): the target counts as reached within 0.5 m");
  }
  if (!(found_prior_weight >= 0 && found_prior_weight < 1))
    return absl::InvalidArgumentError("found_prior_weight must be in [0, 1)");
  if (plan_budget_ms < 0) return absl::InvalidArgumentError("plan_budget_ms must be >= 0");
  if (scan_aim_heights_m.empty() || scan_yaw_offsets.empty())
    return absl::InvalidArgumentError("scan_aim_heights_m and scan_yaw_offsets must not be empty");
  if (!(walk_speed_mps > 0) || !(scan_seconds_per_stop >= 0) || !(scan_seconds_per_object >= 0)) {
    return absl::InvalidArgumentError(
        "walk_speed_mps must be > 0, scan_seconds_per_stop and scan_seconds_per_object >= 0");
  }
  if (!(scan_parallax_m >= 0 && scan_parallax_m <= 0.7) ||
      !(scan_parallax_height_m > 0 && scan_parallax_height_m <= 1.6)) {
    return absl::InvalidArgumentError(
        "scan_parallax_m must be within 0..0.7 and scan_parallax_height_m within (0, 1.6] (the "
        "arm's reach)");
  }
  if (!(scan_within_m >= 0))
    return absl::InvalidArgumentError("scan_within_m must be >= 0 (0: look from the waypoint)");
  if (!(side_view_distance_m >= 0))
    return absl::InvalidArgumentError("side_view_distance_m must be >= 0 (0: no side views)");
  if (absl::StatusOr<search::SideViews> parsed = search::ParseSideViews(side_views); !parsed.ok())
    return parsed.status();
  if (found_prior_half_life <= absl::ZeroDuration())
    return absl::InvalidArgumentError("found_prior_half_life must be positive");
  if (live_event_period <= absl::ZeroDuration())
    return absl::InvalidArgumentError("live_event_period must be positive");
  return absl::OkStatus();
}

void EpisodeRunner::Emit(v1::EpisodeState state, const std::string& message,
                         const std::function<void(v1::EpisodeEvent*)>& details) {
  v1::EpisodeEvent* event = episode_.add_events();
  event->set_episode_id(episode_.id());
  event->set_state(state);
  event->set_message(message);
  *event->mutable_time() = NowTimestamp();
  event->set_progress(std::min(1.0, progress_));
  event->set_distance_walked(Walked());
  event->set_stop_index(stop_index_);
  event->set_stop_count(stop_count_);
  if (details) details(event);
  AddMapData(event);
  episode_.set_state(state);
  episode_.set_distance_walked(Walked());
  publish_(episode_);
}

const world::ShortestPaths* EpisodeRunner::PathsFrom(const std::string& waypoint) {
  const std::optional<int> node = deps_.robot->graph().IndexOf(waypoint);
  if (!node.has_value()) return nullptr;
  auto it = paths_from_.find(*node);
  if (it == paths_from_.end())
    it = paths_from_.emplace(*node, deps_.robot->graph().From(*node)).first;
  return &it->second;
}

double EpisodeRunner::MapDistance(const std::string& from, const std::string& to) {
  const world::ShortestPaths* paths = PathsFrom(from);
  const std::optional<int> goal = deps_.robot->graph().IndexOf(to);
  if (paths == nullptr || !goal.has_value() || !paths->Reachable(*goal)) return 0;
  return paths->distance[static_cast<size_t>(*goal)];
}

std::vector<std::string> EpisodeRunner::MapRoute(const std::string& from, const std::string& to) {
  const world::ShortestPaths* paths = PathsFrom(from);
  const std::optional<int> goal = deps_.robot->graph().IndexOf(to);
  if (paths == nullptr || !goal.has_value()) return {};
  std::vector<int> route = paths->RouteTo(*goal);
  if (!route.empty()) route.erase(route.begin());  // where the robot stands
  return deps_.robot->graph().RouteIds(route);
}

search::TimeModel EpisodeRunner::Model() const {
  search::TimeModel model;
  model.walk_speed_mps = config_.walk_speed_mps;
  model.scan_seconds_per_stop = config_.scan_seconds_per_stop;
  model.scan_seconds_per_object = config_.scan_seconds_per_object;
  model.miss_rate = config_.miss_rate;
  return model;
}

double EpisodeRunner::SecondsLeft() {
  const search::TimeModel model = Model();
  const double home_s =
      ReturnWanted() ? MapDistance(here_, episode_.start_waypoint_id()) / model.walk_speed_mps
                     : 0.0;
  if (found_.has_value()) {
    // Found: what is left is the walk home (from the start of it, or what GraphNav has left).
    if (walk_left_m_.has_value()) return *walk_left_m_ / model.walk_speed_mps;
    return home_s;
  }
  if (policy_ == nullptr) return 0;
  std::vector<search::LegAhead> legs;
  std::string from = here_;
  for (const search::StopAhead& stop : policy_->Ahead(current_unsearched_)) {
    search::LegAhead leg;
    leg.walk_m = (legs.empty() && stop.waypoint_id == current_ && walk_left_m_.has_value())
                     ? *walk_left_m_
                     : MapDistance(from, stop.waypoint_id);
    for (const Instance& inst : instances_) {
      if (inst.object.waypoint_id == stop.waypoint_id) ++leg.objects;
    }
    leg.probability = stop.probability;
    leg.home_m = MapDistance(stop.waypoint_id, episode_.start_waypoint_id());
    legs.push_back(leg);
    from = stop.waypoint_id;
  }
  return search::ExpectedSecondsLeft(model, legs, ReturnWanted());
}

void EpisodeRunner::AddMapData(v1::EpisodeEvent* event) {
  if (std::optional<spot::Pose2> pose = deps_.robot->LastPose())
    SetPose(*pose, event->mutable_robot_pose());
  // Before the first plan there is no route; a plan's own event has it in `plan`.
  if (policy_ == nullptr || event->has_plan()) return;
  const auto waypoint = [&](const std::string& id, v1::Waypoint* out) {
    out->set_id(id);
    if (std::optional<int> node = deps_.robot->graph().IndexOf(id)) {
      out->set_x(deps_.robot->graph().x(*node));
      out->set_y(deps_.robot->graph().y(*node));
    }
  };
  event->set_current_waypoint_id(current_);
  for (const std::string& id : route_ahead_) waypoint(id, event->add_route_ahead());
  if (IsTerminal(event->state())) {
    event->set_seconds_left(0);
    return;
  }
  if (!found_.has_value()) {
    for (const search::StopAhead& stop : policy_->Ahead(current_unsearched_)) {
      if (stop.waypoint_id == current_ && current_unsearched_) continue;
      waypoint(stop.waypoint_id, event->add_stops_ahead());
    }
  }
  for (const Instance* inst : looking_at_) {
    v1::LookedAtObject* out = event->add_looking_at();
    if (inst->object.id > 0) out->set_object_id(absl::StrCat("o", inst->object.id));
    out->set_label(inst->object.label);
    out->mutable_position()->set_x(inst->object.position.x);
    out->mutable_position()->set_y(inst->object.position.y);
    out->mutable_position()->set_z(inst->object.position.z);
  }
  event->set_seconds_left(SecondsLeft());
}

void EpisodeRunner::EmitLive(const WalkProgress& progress) {
  if (!live_) return;
  if (!progress.remaining_route.empty()) route_ahead_ = progress.remaining_route;
  walk_left_m_ = progress.remaining_m;
  v1::EpisodeEvent event;
  event.set_episode_id(episode_.id());
  event.set_state(episode_.state());
  event.set_live(true);
  event.set_message(absl::StrFormat("walking to %s: %.1f m to go", current_, progress.remaining_m));
  *event.mutable_time() = NowTimestamp();
  event.set_progress(std::min(1.0, progress_));
  // The odometer counts a walk when it ends; on the way, the part of the route walked so far.
  event.set_distance_walked(Walked() + std::max(0.0, walk_length_m_ - progress.remaining_m));
  event.set_stop_index(stop_index_);
  event.set_stop_count(stop_count_);
  AddMapData(&event);
  if (progress.pose.has_value()) SetPose(*progress.pose, event.mutable_robot_pose());
  live_(event);
}

absl::Status EpisodeRunner::WalkTo(const std::string& waypoint) {
  current_ = waypoint;
  route_ahead_ = MapRoute(here_, waypoint);
  walk_length_m_ = MapDistance(here_, waypoint);
  walk_left_m_.reset();
  WalkObserver observer;
  observer.period = config_.live_event_period;
  observer.on_progress = [this](const WalkProgress& progress) { EmitLive(progress); };
  absl::Status walked = deps_.robot->NavigateTo(waypoint, observer);
  route_ahead_.clear();
  walk_left_m_.reset();
  walk_length_m_ = 0;
  return walked;
}

EpisodeRunner::Step EpisodeRunner::Finish(v1::EpisodeState state, const std::string& message,
                                          const std::string& reason) {
  (void)deps_.robot->Stow();
  *episode_.mutable_finished() = NowTimestamp();
  episode_.set_failure_reason(reason);
  Emit(state, message, [&](v1::EpisodeEvent* e) { e->set_failure_reason(reason); });
  return Step::kDone;
}

std::optional<EpisodeRunner::Step> EpisodeRunner::EndIfRobotStopped(const absl::Status& status) {
  std::optional<std::string> reason = RobotStopReason(status);
  if (!reason.has_value()) return std::nullopt;
  return Finish(v1::EPISODE_STATE_FAILED, absl::StrCat(*reason, ": ", status.message()), *reason);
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
  if (!remembered.ok() || remembered->empty()) {
    return Finish(v1::EPISODE_STATE_FAILED, "the object memory is empty: explore first",
                  "empty memory");
  }
  const std::vector<MemoryObject>& objects = *remembered;
  const std::string& target = Target();
  std::vector<std::string> labels;
  std::map<std::string, int> instances_of;
  for (const MemoryObject& o : objects) {
    if (instances_of[o.label]++ == 0) labels.push_back(o.label);
  }
  const std::string asked =
      episode_.asked_target().empty()
          ? ""
          : absl::StrCat("target ", target, " (asked: \"", episode_.asked_target(), "\"); ");
  Emit(v1::EPISODE_STATE_REASONING,
       absl::StrCat(asked, "asking where a ", target, " would be, among ", labels.size(),
                    " kinds of remembered objects"));
  v1::ScoreObjectsRequest request;
  request.set_target_label(target);
  for (const std::string& l : labels) request.add_seen_labels(l);
  // What was remembered together at a waypoint is a place with a purpose (a workshop): the
  // scorer judges each label with its neighbours.
  std::map<std::string, std::set<std::string>> labels_at;
  for (const MemoryObject& o : objects) labels_at[o.waypoint_id].insert(o.label);
  for (const auto& [waypoint, together] : labels_at) {
    // Reasoning takes at most 1000 places; a farm has far fewer waypoints.
    if (together.size() < 2 || request.places_size() >= 1000) continue;
    v1::LabelGroup* place = request.add_places();
    for (const std::string& l : together) place->add_labels(l);
  }
  absl::StatusOr<v1::ScoreObjectsResponse> scores = deps_.reasoning->ScoreObjects(request);
  std::map<std::string, v1::ScoredObject> by_label;
  if (scores.ok()) {
    for (const v1::ScoredObject& s : scores->scores()) by_label[s.label()] = s;
    if (scores->degraded()) {
      episode_.set_degraded(true);
      episode_.set_degraded_reason(scores->degraded_reason());
    }
  } else if (scores.status().code() == absl::StatusCode::kInvalidArgument) {
    return Failed(absl::StrCat("reasoning refused the request: ", scores.status().message()));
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
  const bool use_prior =
      !episode_.request().has_use_found_prior() || episode_.request().use_found_prior();
  if (use_prior && last.ok() && last->has_value()) {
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
  return Step::kPlan;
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
  // Whether frames were sent and perception answered none of them.
  bool Unanswered() const { return failed_ > 0 && answered_ == 0; }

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
      ++failed_;
      result_->set_skip_reason(absl::StrCat("detection failed: ", detected.status().message()));
      return std::nullopt;
    }
    ++answered_;
    for (const v1::Detection& d : detected->detections()) {
      // The stop's record keeps the detection, not its picture (the find keeps that).
      v1::Detection* kept = result_->add_detections();
      *kept = d;
      kept->clear_crop_jpeg();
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
  int answered_ = 0, failed_ = 0;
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
  // However the scan ends: whether perception answered none of its frames.
  struct RecordUnanswered {
    const DetectionPipeline& pipeline;
    bool& unanswered;
    ~RecordUnanswered() { unanswered = pipeline.Unanswered(); }
  } record{pipeline, perception_unanswered_};
  // Whether a failed motion or look means the robot stopped (estop, lease, localization): the scan
  // ends and the episode learns why; any other failure only skips that view.
  auto robot_stopped = [&](const absl::Status& s) {
    if (!RobotStopReason(s).has_value()) return false;
    robot_stopped_ = s;
    return true;
  };
  // Looks at `object` (and around it); returns the target's detection with a position once one of
  // the frames so far shows it. The last frame may still be in flight.
  auto look = [&](const geometry::Vec3& object) -> std::optional<v1::Detection> {
    // What is left by an object may lie on the ground beside it or on the table above it, and one
    // view of the hand camera (±23° vertically) does not hold both from a metre away: an object
    // low enough is looked at at each of the heights things are put at; a higher one at itself.
    std::vector<geometry::Vec3> aims = {object};
    if (object.z <= config_.scan_aim_heights_m.back()) {
      aims.clear();
      for (double z : config_.scan_aim_heights_m) aims.push_back({object.x, object.y, z});
    }
    struct View {
      geometry::Vec3 aim;
      double yaw_offset = 0;
      double sideways_m = 0;
      std::optional<double> hand_height_m;
    };
    std::vector<View> views;
    for (const geometry::Vec3& aim : aims) {
      for (double offset : config_.scan_yaw_offsets) views.push_back({aim, offset, 0, std::nullopt});
    }
    if (config_.scan_parallax_m > 0) {
      // At the object's own height: what it hides sits beside it.
      geometry::Vec3 level = aims.front();
      for (const geometry::Vec3& aim : aims) {
        if (std::abs(aim.z - object.z) < std::abs(level.z - object.z)) level = aim;
      }
      for (double side : {config_.scan_parallax_m, -config_.scan_parallax_m})
        views.push_back({level, 0, side, config_.scan_parallax_height_m});
    }
    for (const View& view : views) {
      if (cancelled_.load()) return pipeline.Drain(capture_out);
      if (absl::Status s = deps_.robot->LookAt(view.aim, view.yaw_offset, false, view.sideways_m,
                                               view.hand_height_m);
          !s.ok()) {
        if (robot_stopped(s)) return pipeline.Drain(capture_out);
        continue;
      }
      absl::StatusOr<v1::DetectRequest> capture = deps_.robot->Capture();
      if (!capture.ok()) {
        result->set_skip_reason(absl::StrCat("a capture failed: ", capture.status().message()));
        continue;
      }
      capture->set_min_confidence(min_confidence);
      capture->add_labels(req.target_label());
      capture->set_crop_jpeg_max_bytes(config_.found_image_max_bytes);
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
  // Where each object was looked at from: its side views go round from that line of sight.
  std::vector<std::optional<geometry::Vec3>> looked_from(here.size());
  if (mode.from_waypoint) {
    for (size_t i = 0; i < here.size(); ++i) {
      const geometry::Vec3& object = here[i];
      absl::StatusOr<geometry::Vec3> standing = deps_.robot->Position();
      if (standing.ok() && config_.scan_within_m > 0 &&
          std::hypot(object.x - standing->x, object.y - standing->y) > config_.scan_within_m) {
        // The frames so far are read before the robot walks on: the target may be in them.
        if (std::optional<v1::Detection> d = pipeline.Drain(capture_out)) return d;
        if (cancelled_.load()) return std::nullopt;
        // Not reached: it is looked at from where the robot stands.
        if (absl::Status s = deps_.robot->WalkNear(object, config_.scan_within_m);
            !s.ok() && robot_stopped(s)) {
          return std::nullopt;
        }
        standing = deps_.robot->Position();
      }
      if (standing.ok()) looked_from[i] = *standing;
      if (std::optional<v1::Detection> d = look(object)) return d;
    }
    // Every frame is read before the robot walks anywhere: the target may be in the last one.
    if (std::optional<v1::Detection> d = pipeline.Drain(capture_out)) return d;
  }
  if (!mode.side_views || config_.side_view_distance_m <= 0) return std::nullopt;
  // Not in sight from the waypoint: the remembered object itself may hide it. Look again from the
  // side, a step off the line of sight.
  for (size_t i = 0; i < here.size(); ++i) {
    const geometry::Vec3& object = here[i];
    absl::StatusOr<geometry::Vec3> from = deps_.robot->Position();
    if (!from.ok() || cancelled_.load()) break;
    if (looked_from[i].has_value()) from = *looked_from[i];
    const double away = std::atan2(from->y - object.y, from->x - object.x);
    for (double side : {config_.side_view_angle, -config_.side_view_angle}) {
      const double a = away + side;
      const geometry::Vec3 viewpoint = {object.x + config_.side_view_distance_m * std::cos(a),
                                        object.y + config_.side_view_distance_m * std::sin(a), 0};
      if (absl::Status s = deps_.robot->WalkNear(viewpoint, 0.0); !s.ok()) {
        if (robot_stopped(s)) return std::nullopt;
        continue;
      }
      if (std::optional<v1::Detection> d = look(object)) return d;
      if (std::optional<v1::Detection> d = pipeline.Drain(capture_out)) return d;
    }
  }
  return std::nullopt;
}

absl::StatusOr<std::vector<search::OrderedStop>> EpisodeRunner::ServicePlanner::Plan(
    const search::PlanInput& input) {
  return runner_->PlanWithService(input);
}

void EpisodeRunner::AddRoomSearchInputs(v1::PlanSearchRequest* request) {
  if (!room_inputs_.has_value()) {
    room_inputs_.emplace();
    v1::ScoreRoomsRequest rooms;
    rooms.set_target_label(Target());
    for (const auto& [room, members] : deps_.robot->rooms()) rooms.add_room_names(room);
    absl::StatusOr<v1::ScoreRoomsResponse> room_scores = deps_.reasoning->ScoreRooms(rooms);
    v1::SimilarityRequest similarity;
    similarity.set_target_label(Target());
    std::set<std::string> labels;
    for (const Instance& inst : instances_) labels.insert(inst.object.label);
    for (const std::string& l : labels) similarity.add_labels(l);
    absl::StatusOr<v1::SimilarityResponse> similar = deps_.reasoning->Similarity(similarity);
    if (!room_scores.ok() || !similar.ok()) {
      episode_.set_degraded(true);
      episode_.set_degraded_reason(
          "room search without reasoning: rooms and similarities unavailable");
    }
    if (room_scores.ok()) {
      for (const v1::RoomScore& r : room_scores->scores()) {
        v1::RoomProbability* out = room_inputs_->add_rooms();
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
    for (const Instance& inst : instances_) {
      double& best = by_waypoint[inst.object.waypoint_id];
      best = std::max(best, by_label[inst.object.label]);
    }
    for (const auto& [w, s] : by_waypoint) {
      v1::WaypointSimilarity* out = room_inputs_->add_similarity();
      out->set_waypoint_id(w);
      out->set_similarity(s);
    }
  }
  *request->mutable_rooms() = room_inputs_->rooms();
  *request->mutable_similarity() = room_inputs_->similarity();
}

absl::StatusOr<std::vector<search::OrderedStop>> EpisodeRunner::PlanWithService(
    const search::PlanInput& input) {
  const v1::FindObjectRequest& req = episode_.request();
  v1::PlanSearchRequest request;
  *request.mutable_graph() = deps_.robot->graph_proto();
  request.set_start_waypoint_id(input.start_waypoint_id);
  request.set_objective(req.method());
  request.set_solver(req.solver().empty() ? "auto" : req.solver());
  // The planner orders every stop; the policy applies the give-up rule as stops are searched.
  v1::PlanParams& params = *request.mutable_params();
  params.set_stop_mass(1.0);
  params.set_time_budget_ms(config_.plan_budget_ms);
  params.set_miss_rate(config_.miss_rate);
  params.set_walk_speed_mps(config_.walk_speed_mps);
  params.set_scan_seconds_per_stop(config_.scan_seconds_per_stop);
  params.set_scan_seconds_per_object(config_.scan_seconds_per_object);
  for (const search::Candidate& c : input.objects) {
    v1::ScoredObject* o = request.add_objects();
    o->set_label(c.label);
    o->set_waypoint_id(c.waypoint_id);
    o->set_probability(c.probability);
  }
  if (req.method() == "room_search") AddRoomSearchInputs(&request);
  absl::StatusOr<v1::PlanSearchResponse> plan = deps_.planning->PlanSearch(request);
  if (!plan.ok()) return plan.status();
  *episode_.add_plans() = *plan;
  stop_count_ = stop_index_ + plan->stops_size();
  std::vector<std::string> route;
  std::vector<search::OrderedStop> stops;
  for (const v1::PlannedStop& s : plan->stops()) {
    route.push_back(s.waypoint_id());
    stops.push_back({s.waypoint_id(), s.score()});
  }
  Emit(v1::EPISODE_STATE_PLANNING,
       absl::StrFormat(
           "%s plan from %s: %d stops (%s), %.1f m in all, about %.0f s to find", req.method(),
           input.start_waypoint_id, plan->stops_size(), absl::StrJoin(route, " → "),
           plan->stops_size() > 0 ? plan->stops(plan->stops_size() - 1).cumulative_distance() : 0.0,
           plan->expected_seconds()),
       [&](v1::EpisodeEvent* e) { *e->mutable_plan() = *plan; });
  return stops;
}

EpisodeRunner::Step EpisodeRunner::Plan() {
  const v1::FindObjectRequest& req = episode_.request();
  search::SearchConfig search;
  search.stop_mass = req.has_stop_mass() ? req.stop_mass() : config_.stop_mass;
  search.replan = req.replan();
  search.miss_rate = config_.miss_rate;
  search.revisit_searched = planning::WeighsStopsByProbability(req.method());
  absl::StatusOr<search::SideViews> side_views =
      search::ParseSideViews(req.side_views().empty() ? config_.side_views : req.side_views());
  search.side_views = side_views.ok() ? *side_views : search::SideViews::kSecondPass;
  if (config_.side_view_distance_m <= 0 && search.side_views != search::SideViews::kNever)
    search.side_views = search::SideViews::kNever;
  std::vector<search::Candidate> candidates;
  for (const Instance& inst : instances_)
    candidates.push_back({inst.object.label, inst.object.waypoint_id, inst.probability});
  policy_ = std::make_unique<search::SearchPolicy>(search, std::move(candidates), &planner_);
  search::SearchCosts costs;
  costs.time = Model();
  costs.distance_m = [this](const std::string& from, const std::string& to) {
    return MapDistance(from, to);
  };
  for (const Instance& inst : instances_) ++costs.objects_at[inst.object.waypoint_id];
  costs.side_view_distance_m = config_.side_view_distance_m;
  costs.side_view_angle = config_.side_view_angle;
  policy_->set_costs(std::move(costs));
  if (absl::Status begun = policy_->Begin(here_); !begun.ok())
    return Failed(absl::StrCat("planning failed: ", begun.message()));
  return Step::kNavigate;
}

EpisodeRunner::Step EpisodeRunner::NotFound() {
  switch (policy_->ending()) {
    case search::Ending::kGaveUp:
      return Finish(
          v1::EPISODE_STATE_NOT_FOUND,
          absl::StrFormat(
              "not found: the stops searched held %.0f%% of the probability (give up at %.0f%%)",
              100 * policy_->progress(),
              100 * (episode_.request().has_stop_mass() ? episode_.request().stop_mass()
                                                        : config_.stop_mass)));
    case search::Ending::kStopLimit:
      return Finish(v1::EPISODE_STATE_NOT_FOUND,
                    absl::StrCat("not found: the search reached its limit of ",
                                 policy_->max_stops(), " stops"));
    default:
      return Finish(
          v1::EPISODE_STATE_NOT_FOUND,
          skipped_ > 0
              ? absl::StrCat("not found: every reachable stop was searched (", stop_index_,
                             " stops, ", skipped_, " could not be reached)")
              : absl::StrCat("not found: every stop was searched (", stop_index_, " stops)"));
  }
}

EpisodeRunner::Step EpisodeRunner::Navigate() {
  absl::StatusOr<std::optional<search::Visit>> next = policy_->Next(here_);
  if (!next.ok()) return Failed(absl::StrCat("planning failed: ", next.status().message()));
  if (!next->has_value()) return NotFound();
  if ((*next)->second_pass && !visit_.second_pass) {
    Emit(v1::EPISODE_STATE_PLANNING,
         "not seen from the waypoints: searching the stops again from beside the remembered "
         "objects");
  }
  visit_ = **next;
  stop_index_ = visit_.index;
  progress_ = policy_->progress();
  stop_started_ = absl::Now();
  stop_ = v1::StopResult();
  stop_.set_index(stop_index_);
  stop_.set_waypoint_id(visit_.waypoint_id);
  stop_.set_probability(visit_.probability);
  current_ = visit_.waypoint_id;
  current_unsearched_ = true;
  looking_at_.clear();
  route_ahead_ = MapRoute(here_, current_);
  Emit(v1::EPISODE_STATE_NAVIGATING,
       absl::StrFormat("to stop %d of %d: %s (p = %.2f)", stop_index_, stop_count_,
                       visit_.waypoint_id, visit_.probability));
  absl::Status moved = WalkTo(visit_.waypoint_id);
  if (!moved.ok()) {
    if (std::optional<Step> end = EndIfRobotStopped(moved)) return *end;
    ++skipped_;
    current_unsearched_ = false;
    stop_.set_skipped(true);
    stop_.set_skip_reason(absl::StrCat("navigation failed twice: ", moved.message()));
    CloseStop();
    Emit(v1::EPISODE_STATE_NAVIGATING,
         absl::StrCat("skipped ", visit_.waypoint_id, ": ", stop_.skip_reason()),
         [&](v1::EpisodeEvent* e) { *e->mutable_stop() = stop_; });
    return Step::kNavigate;
  }
  here_ = visit_.waypoint_id;
  return Step::kScan;
}

void EpisodeRunner::CloseStop() {
  stop_.set_distance_walked(Walked());
  stop_.set_seconds(absl::ToDoubleSeconds(absl::Now() - stop_started_));
  *episode_.add_stops() = stop_;
}

EpisodeRunner::Step EpisodeRunner::ScanStop() {
  looking_at_.clear();
  for (const Instance& inst : instances_) {
    if (inst.object.waypoint_id == visit_.waypoint_id) looking_at_.push_back(&inst);
  }
  Emit(v1::EPISODE_STATE_SCANNING,
       absl::StrCat("looking for the ", Target(), " at ", visit_.waypoint_id,
                    visit_.from_waypoint ? "" : " from beside the remembered objects"));
  found_ =
      Scan(visit_.waypoint_id, {visit_.from_waypoint, visit_.side_views}, &stop_, &found_view_);
  stop_.set_found(found_.has_value());
  if (!found_.has_value() && !robot_stopped_.ok()) {
    // Not searched: the robot stopped looking.
    stop_.set_skipped(true);
    stop_.set_skip_reason(std::string(robot_stopped_.message()));
    CloseStop();
    return *EndIfRobotStopped(robot_stopped_);
  }
  if (!found_.has_value() && perception_unanswered_) {
    // Not searched either: the camera looked, but nothing read what it saw.
    current_unsearched_ = false;
    looking_at_.clear();
    stop_.set_skipped(true);
    stop_.set_skip_reason(absl::StrCat("perception unavailable (", stop_.skip_reason(), ")"));
    CloseStop();
    episode_.set_degraded(true);
    episode_.set_degraded_reason(
        absl::StrCat("perception unavailable: ", visit_.waypoint_id, " was not searched"));
    if (++perception_outages_ >= config_.perception_outage_stops) {
      return Finish(v1::EPISODE_STATE_FAILED,
                    absl::StrFormat("perception unavailable at %d stops in a row: %s",
                                    perception_outages_, stop_.skip_reason()),
                    "perception unavailable");
    }
    Emit(v1::EPISODE_STATE_SCANNING,
         absl::StrCat("could not look for the ", Target(), " at ", visit_.waypoint_id, ": ",
                      stop_.skip_reason(), "; the stop does not count as searched"),
         [&](v1::EpisodeEvent* e) { *e->mutable_stop() = stop_; });
    return Step::kNavigate;
  }
  perception_outages_ = 0;
  CloseStop();
  current_unsearched_ = false;
  if (!found_.has_value()) {
    if (absl::Status s = policy_->SearchedInVain(visit_); !s.ok())
      return Failed(absl::StrCat("planning failed: ", s.message()));
  }
  progress_ = policy_->progress();
  if (found_.has_value()) episode_.set_found_image(found_->crop_jpeg());
  Emit(v1::EPISODE_STATE_SCANNING,
       found_.has_value() ? absl::StrFormat("found the %s at %s (confidence %.2f)", Target(),
                                            visit_.waypoint_id, found_->confidence())
                          : absl::StrCat("no ", Target(), " at ", visit_.waypoint_id),
       [&](v1::EpisodeEvent* e) {
         *e->mutable_stop() = stop_;
         *e->mutable_detections() = stop_.detections();
         // The one event that carries the picture: the tablet shows it at once.
         if (found_.has_value()) e->set_found_image(found_->crop_jpeg());
       });
  looking_at_.clear();
  if (!found_.has_value()) return Step::kNavigate;

  found_waypoint_ = visit_.waypoint_id;
  found_position_ = {found_->position_map().x(), found_->position_map().y(),
                     found_->position_map().z()};
  episode_.set_found(true);
  episode_.set_found_waypoint_id(found_waypoint_);
  *episode_.mutable_found_position() = found_->position_map();
  (void)deps_.memory->RecordFound({Target(), found_waypoint_, found_position_, absl::Now()});
  outcome_ = absl::StrFormat("found the %s at %s", Target(), found_waypoint_);
  if (Wanted(&v1::FindObjectRequest::has_approach, &v1::FindObjectRequest::approach))
    return Step::kApproach;
  return Step::kReturn;
}

EpisodeRunner::Step EpisodeRunner::Approach() {
  Emit(v1::EPISODE_STATE_APPROACHING,
       absl::StrFormat("walking up to the %s at (%.2f, %.2f)", Target(), found_position_.x,
                       found_position_.y));
  if (absl::Status s = deps_.robot->WalkUpTo(found_position_, config_.approach_standoff_m);
      !s.ok()) {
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
  std::string grasp_note;
  // Close up, with the hand drawn back; then from above (the detection's position may be on the
  // top face, which the drawn-back hand sees edge-on).
  absl::StatusOr<v1::DetectRequest> view = absl::UnavailableError("no view");
  absl::StatusOr<v1::DetectResponse> again = absl::UnavailableError("no view");
  for (bool close : {true, false}) {
    view = deps_.robot->LookAt(found_position_, 0, close).ok()
               ? deps_.robot->Capture()
               : absl::StatusOr<v1::DetectRequest>(found_view_);
    again = view.ok() ? [&] {
      v1::DetectRequest r = *view;
      r.add_labels(Target());
      r.set_min_confidence(0.5);  // close up and maybe skewed: the target is known to be here
      r.set_crop_jpeg_max_bytes(config_.found_image_max_bytes);
      return deps_.perception->Detect(r);
    }() : absl::StatusOr<v1::DetectResponse>(view.status());
    if (again.ok() && again->detections_size() > 0) break;
  }
  if (again.ok() && again->detections_size() > 0) {
    v1::SegmentAndGraspRequest g;
    *g.mutable_image() = view->image();
    *g.mutable_depth() = view->depth();
    *g.mutable_intrinsics() = view->intrinsics();
    *g.mutable_camera_pose() = view->camera_pose();
    *g.mutable_box() = again->detections(0).box();
    absl::StatusOr<v1::SegmentAndGraspResponse> grasp = deps_.perception->SegmentAndGrasp(g);
    if (grasp.ok() && grasp->grasp_found()) {
      absl::Status picked = deps_.robot->Grasp(grasp->grasp().pixel_x(), grasp->grasp().pixel_y());
      if (std::optional<Step> end = EndIfRobotStopped(picked)) return *end;
      episode_.set_grasped(picked.ok());
      grasp_note = picked.ok() ? "grasped" : absl::StrCat("the grasp failed: ", picked.message());
      // What the robot saw just before it tried: for the worker to judge the failed grasp.
      if (!picked.ok()) episode_.set_grasp_image(again->detections(0).crop_jpeg());
    } else {
      grasp_note = absl::StrCat("no grasp: ", grasp.ok() ? grasp->rejection_reason()
                                                         : std::string(grasp.status().message()));
    }
  } else {
    grasp_note = "no grasp: the target was not seen close up";
  }
  // A failed grasp does not fail the search (as in the paper): the target was found.
  Emit(v1::EPISODE_STATE_GRASPING, grasp_note);
  outcome_ = absl::StrCat(outcome_, "; ", grasp_note);
  return Step::kReturn;
}

EpisodeRunner::Step EpisodeRunner::ReturnToStart() {
  if (ReturnWanted()) {
    current_ = episode_.start_waypoint_id();
    route_ahead_ = MapRoute(here_, current_);
    Emit(v1::EPISODE_STATE_RETURNING, absl::StrCat("returning to ", episode_.start_waypoint_id()));
    if (absl::Status s = WalkTo(episode_.start_waypoint_id()); !s.ok()) {
      if (std::optional<Step> end = EndIfRobotStopped(s)) return *end;
      return Finish(v1::EPISODE_STATE_FAILED,
                    absl::StrCat(outcome_, ", but could not return: ", s.message()),
                    absl::StrCat("return failed: ", s.message()));
    }
  }
  progress_ = 1.0;
  return Finish(v1::EPISODE_STATE_SUCCEEDED,
                absl::StrFormat("%s; %.1f m walked", outcome_, Walked()));
}

v1::Episode EpisodeRunner::Run(v1::Episode episode) {
  episode_ = std::move(episode);
  start_distance_ = deps_.robot->distance_walked();
  deps_.robot->AllowLeaseRetakes(1);
  v1::FindObjectRequest& req = *episode_.mutable_request();
  if (req.method().empty()) req.set_method(planning::kDefaultObjective);
  Step step = Step::kReason;
  while (step != Step::kDone) {
    if (cancelled_.load()) {
      Finish(v1::EPISODE_STATE_CANCELLED, "cancelled: the robot stopped");
      break;
    }
    switch (step) {
      case Step::kReason:
        step = Reason();
        break;
      case Step::kPlan:
        step = Plan();
        break;
      case Step::kNavigate:
        step = Navigate();
        break;
      case Step::kScan:
        step = ScanStop();
        break;
      case Step::kApproach:
        step = Approach();
        break;
      case Step::kGrasp:
        step = GraspTarget();
        break;
      case Step::kReturn:
        step = ReturnToStart();
        break;
      case Step::kDone:
        break;
    }
  }
  return episode_;
}

}  // namespace losae::orchestrator
