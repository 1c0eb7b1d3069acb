#include "services/orchestrator/core/explorer.h"

#include <cmath>
#include <set>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "common/geometry/pose_v1.h"
#include "common/search/look_plan.h"
#include "common/spot_client/robot_error.h"
#include "google/protobuf/util/time_util.h"
#include "services/orchestrator/core/stop_scan.h"

namespace losae::orchestrator {
namespace {

using google::protobuf::util::TimeUtil;

}  // namespace

absl::Status ExploreConfig::Validate() const {
  if (!(sweep_degrees >= 0 && sweep_degrees <= 360))
    return absl::InvalidArgumentError("sweep_degrees must be in [0, 360]");
  if (sweep_steps < 1 || sweep_steps > 36)
    return absl::InvalidArgumentError("sweep_steps must be in 1..36");
  if (headings < 1 || headings > 8) return absl::InvalidArgumentError("headings must be in 1..8");
  if (pitches.empty()) return absl::InvalidArgumentError("at least one camera pitch is needed");
  for (const RaisedRing& ring : raised_rings) {
    if (ring.views < 1 || ring.views > 36)
      return absl::InvalidArgumentError("a raised ring's views must be in 1..36");
    if (!(ring.distance_m > 0))
      return absl::InvalidArgumentError("a raised ring's distance_m must be positive");
  }
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return absl::InvalidArgumentError("min_confidence must be in [0, 1]");
  if (!(merge_radius_m > 0)) return absl::InvalidArgumentError("merge_radius_m must be positive");
  if (!(check_radius_m >= 0)) return absl::InvalidArgumentError("check_radius_m must be >= 0");
  return visibility.Validate();
}

absl::StatusOr<std::vector<ExploreConfig::RaisedRing>> ParseRaisedRings(absl::string_view text) {
  std::vector<ExploreConfig::RaisedRing> rings;
  if (text.empty() || text == "none") return rings;
  for (absl::string_view part : absl::StrSplit(text, ',')) {
    const std::vector<absl::string_view> fields = absl::StrSplit(part, '/');
    ExploreConfig::RaisedRing ring;
    if (fields.size() != 3 || !absl::SimpleAtoi(fields[0], &ring.views) ||
        !absl::SimpleAtod(fields[1], &ring.distance_m) ||
        !absl::SimpleAtod(fields[2], &ring.height_m)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "raised ring \"", part, "\" is not VIEWS/DISTANCE_M/HEIGHT_M (e.g. 8/2.0/0.9)"));
    }
    rings.push_back(ring);
  }
  return rings;
}

std::string RaisedRingsText(const std::vector<ExploreConfig::RaisedRing>& rings) {
  if (rings.empty()) return "none";
  return absl::StrJoin(rings, ",", [](std::string* out, const ExploreConfig::RaisedRing& ring) {
    absl::StrAppend(out, ring.views, "/", ring.distance_m, "/", ring.height_m);
  });
}

StaleSplit SplitStale(const std::vector<std::string>& waypoints,
                      const std::map<std::string, absl::Time>& last_swept, absl::Time now,
                      absl::Duration stale_after) {
  StaleSplit split;
  for (const std::string& w : waypoints) {
    auto swept = last_swept.find(w);
    const bool fresh = swept != last_swept.end() && now - swept->second <= stale_after;
    (fresh ? split.fresh : split.stale).push_back(w);
  }
  return split;
}

v1::SeenObject ToSeenObject(const MemoryObject& o, const MemoryPolicy& policy) {
  v1::SeenObject out;
  out.set_id(absl::StrCat("o", o.id));
  out.set_label(o.label);
  out.set_waypoint_id(o.waypoint_id);
  geometry::PointToV1(o.position, out.mutable_position());
  out.set_confidence(o.confidence);
  geometry::PoseToV1(o.camera_pose, "map", out.mutable_camera_pose());
  *out.mutable_first_seen() = TimeUtil::MicrosecondsToTimestamp(absl::ToUnixMicros(o.first_seen));
  *out.mutable_last_seen() = TimeUtil::MicrosecondsToTimestamp(absl::ToUnixMicros(o.last_seen));
  out.set_sightings(o.sightings);
  out.set_misses(o.misses);
  switch (StateOf(o, policy)) {
    case ObjectState::kPresent: out.set_state(v1::OBJECT_STATE_PRESENT); break;
    case ObjectState::kUnconfirmed: out.set_state(v1::OBJECT_STATE_UNCONFIRMED); break;
    case ObjectState::kGone: out.set_state(v1::OBJECT_STATE_GONE); break;
  }
  return out;
}

namespace {

// The waypoints to explore (all of the map's when none are named), each on the map.
absl::StatusOr<std::vector<std::string>> WaypointsToExplore(const RobotSession& robot,
                                                            const std::vector<std::string>& named) {
  std::vector<std::string> waypoints = named;
  if (waypoints.empty()) {
    for (int node = 0; node < robot.graph().size(); ++node)
      waypoints.push_back(robot.graph().id(node));
  }
  for (const std::string& w : waypoints) {
    if (!robot.graph().IndexOf(w).has_value()) {
      return absl::InvalidArgumentError(
          absl::StrCat("waypoint \"", w, "\" is not on the robot's map"));
    }
  }
  return waypoints;
}

// The shortest walk through them all from where the robot is (eq. 3 with no score term is the
// shortest open path), then those it cannot reach (reported as failures).
absl::StatusOr<std::vector<std::string>> TourOrder(RobotSession& robot, PlanningClient& planning,
                                                   const std::vector<std::string>& waypoints) {
  absl::StatusOr<std::string> start = robot.CurrentWaypoint();
  if (!start.ok()) return start.status();
  v1::PlanSearchRequest plan_request;
  *plan_request.mutable_graph() = robot.graph_proto();
  plan_request.set_start_waypoint_id(*start);
  plan_request.set_objective("losae");
  plan_request.set_solver("auto");
  plan_request.mutable_params()->set_score_weight(0);
  plan_request.mutable_params()->set_stop_mass(1.0);
  for (const std::string& w : waypoints) {
    v1::ScoredObject* o = plan_request.add_objects();
    o->set_label("waypoint");
    o->set_waypoint_id(w);
    o->set_probability(1.0 / static_cast<double>(waypoints.size()));
  }
  absl::StatusOr<v1::PlanSearchResponse> plan = planning.PlanSearch(plan_request);
  if (!plan.ok()) return plan.status();
  std::vector<std::string> order;
  for (const v1::PlannedStop& stop : plan->stops()) order.push_back(stop.waypoint_id());
  for (const std::string& w : plan->unreachable_waypoint_ids()) order.push_back(w);
  return order;
}

// One frame where the hand camera now points, and what perception read in it.
struct Frame {
  v1::DetectRequest capture;
  v1::DetectResponse detected;
};
// nullopt when the capture failed (said on `event`: the sweep goes on without it).
absl::StatusOr<std::optional<Frame>> ReadFrame(RobotSession& robot, PerceptionClient& perception,
                                               const ExploreConfig& config,
                                               v1::ExploreEvent* event) {
  absl::StatusOr<v1::DetectRequest> capture = robot.Capture();
  if (!capture.ok()) {
    event->set_message(absl::StrCat("a capture failed: ", capture.status().message()));
    return std::nullopt;
  }
  capture->set_min_confidence(config.min_confidence);
  absl::StatusOr<v1::DetectResponse> detected = perception.Detect(*capture);
  if (!detected.ok()) return detected.status();
  return Frame{*std::move(capture), *std::move(detected)};
}

// One waypoint's sweeps: every heading, pitch and sweep step, then the raised rings, each frame's
// detections recorded in the memory (new objects onto `event`, every object seen into
// `seen_ids`). The detections. With `observations` (ExploreConfig::update_memory) the frames go
// there instead, for ApplyStop.
absl::StatusOr<int> SweepWaypoint(RobotSession& robot, PerceptionClient& perception,
                                  ObjectMemory& memory, const std::string& waypoint,
                                  const ExploreConfig& config, const std::atomic<bool>& cancelled,
                                  const std::vector<RememberedPlace>& remembered,
                                  StopObservations* observations, v1::ExploreEvent* event,
                                  std::set<int64_t>* seen_ids) {
  absl::StatusOr<spot::RobotStatus> status = robot.Status();
  if (!status.ok()) return status.status();
  const double base_yaw = status->map_pose.yaw;
  int detections = 0;
  // Reads the view the hand is in: its detections onto `observations` or into the memory.
  const auto take_frame = [&]() -> absl::Status {
    absl::StatusOr<std::optional<Frame>> frame = ReadFrame(robot, perception, config, event);
    if (!frame.ok()) return frame.status();
    if (!frame->has_value()) return absl::OkStatus();
    const v1::DetectRequest& capture = (*frame)->capture;
    const v1::DetectResponse& found = (*frame)->detected;
    if (observations != nullptr) {
      ObserveFrame(capture, found, remembered, observations);
      for (const v1::Detection& d : found.detections()) detections += d.has_position();
      return absl::OkStatus();
    }
    for (const v1::Detection& d : found.detections()) {
      if (!d.has_position()) continue;
      ++detections;
      Sighting sighting{d.label(),
                        waypoint,
                        {d.position_map().x(), d.position_map().y(), d.position_map().z()},
                        d.confidence(),
                        geometry::PoseFromV1(capture.camera_pose()),
                        absl::Now()};
      absl::StatusOr<std::pair<MemoryObject, bool>> recorded =
          memory.Record(sighting, config.merge_radius_m);
      if (!recorded.ok()) return recorded.status();
      if (recorded->second) *event->add_new_objects() = ToSeenObject(recorded->first);
      seen_ids->insert(recorded->first.id);
    }
    return absl::OkStatus();
  };
  for (int h = 0; h < config.headings; ++h) {
    if (config.headings > 1) {
      if (absl::Status s = robot.TurnTo(base_yaw + 2 * M_PI * h / config.headings); !s.ok())
        return s;
    }
    for (double pitch : config.pitches) {
      for (int step = 0; step < config.sweep_steps; ++step) {
        if (cancelled.load()) return absl::CancelledError("exploration cancelled");
        const double half = config.sweep_degrees * M_PI / 360;
        const double yaw =
            config.sweep_steps == 1 ? 0 : half - 2 * half * step / (config.sweep_steps - 1);
        if (absl::Status s = robot.LookAlong(yaw, pitch); !s.ok()) return s;
        if (absl::Status s = take_frame(); !s.ok()) return s;
      }
    }
  }
  if (!config.raised_rings.empty()) {
    absl::StatusOr<geometry::Vec3> here = robot.Position();
    if (!here.ok()) return here.status();
    for (const ExploreConfig::RaisedRing& ring : config.raised_rings) {
      for (const search::Look& look :
           search::RingLooks(*here, ring.views, ring.distance_m, ring.height_m, base_yaw)) {
        if (cancelled.load()) return absl::CancelledError("exploration cancelled");
        if (absl::Status s = robot.LookAt(look.aim); !s.ok()) return s;
        if (absl::Status s = take_frame(); !s.ok()) return s;
      }
    }
  }
  return detections;
}

// The sweep's looks at what it left unsettled (ExploreConfig::check_radius_m): the detections.
absl::StatusOr<int> CheckUnsettled(RobotSession& robot, PerceptionClient& perception,
                                   const ExploreConfig& config,
                                   const std::atomic<bool>& cancelled,
                                   const std::vector<RememberedPlace>& remembered,
                                   StopObservations* observations, v1::ExploreEvent* event) {
  absl::StatusOr<geometry::Vec3> here = robot.Position();
  if (!here.ok()) return here.status();
  int detections = 0;
  for (const RememberedPlace& place : remembered) {
    if (observations->Settled(place.id) ||
        std::hypot(place.position.x - here->x, place.position.y - here->y) > config.check_radius_m)
      continue;
    for (double yaw_offset : config.check_yaw_offsets) {
      if (cancelled.load()) return absl::CancelledError("exploration cancelled");
      if (absl::Status s = robot.LookAt(place.position, yaw_offset); !s.ok()) return s;
      absl::StatusOr<std::optional<Frame>> frame = ReadFrame(robot, perception, config, event);
      if (!frame.ok()) return frame.status();
      if (!frame->has_value()) continue;
      ObserveFrame((*frame)->capture, (*frame)->detected, remembered, observations);
      for (const v1::Detection& d : (*frame)->detected.detections()) detections += d.has_position();
    }
  }
  return detections;
}

int RememberedCount(ObjectMemory& memory) {
  absl::StatusOr<std::vector<MemoryObject>> objects = memory.List();
  return objects.ok() ? static_cast<int>(objects->size()) : 0;
}

// The sweep's frames into the memory (ObjectMemory::ApplyStop); what it changed onto `event`.
absl::Status ApplySweep(ObjectMemory& memory, const StopObservations& observations,
                        const std::string& waypoint, const ExploreConfig& config,
                        v1::ExploreEvent* event, std::set<int64_t>* seen_ids) {
  absl::StatusOr<MemoryChanges> changed =
      memory.ApplyStop(observations, waypoint, absl::Now(), config.memory_policy);
  if (!changed.ok()) return changed.status();
  v1::MemoryChanges* out = event->mutable_memory();
  out->set_refreshed(changed->refreshed);
  out->set_added(changed->added);
  out->set_moved(changed->moved);
  out->set_missed(changed->missed);
  out->set_gone(changed->gone);
  seen_ids->insert(observations.matched().begin(), observations.matched().end());
  seen_ids->insert(changed->added_ids.begin(), changed->added_ids.end());
  if (changed->added_ids.empty()) return absl::OkStatus();
  absl::StatusOr<std::vector<MemoryObject>> objects = memory.List();
  if (!objects.ok()) return objects.status();
  const std::set<int64_t> added(changed->added_ids.begin(), changed->added_ids.end());
  for (const MemoryObject& o : *objects)
    if (added.count(o.id)) *event->add_new_objects() = ToSeenObject(o, config.memory_policy);
  return absl::OkStatus();
}

std::string Rounded(absl::Duration d) {
  return absl::FormatDuration(absl::Trunc(d, absl::Seconds(1)));
}

}  // namespace

absl::Status Explore(RobotSession& robot, PlanningClient& planning, PerceptionClient& perception,
                     ObjectMemory& memory, const ExploreScope& scope, const ExploreConfig& config,
                     const ExploreProgress& progress, const std::atomic<bool>& cancelled) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (scope.stale_after.has_value() && *scope.stale_after < absl::ZeroDuration())
    return absl::InvalidArgumentError("stale_after must not be negative");
  robot.AllowRecoveries(1);  // a lost lease, localization or login, once each, as in a search
  absl::StatusOr<std::vector<std::string>> waypoints = WaypointsToExplore(robot, scope.waypoints);
  if (!waypoints.ok()) return waypoints.status();
  std::vector<std::string> fresh;
  if (scope.stale_after.has_value()) {
    absl::StatusOr<std::map<std::string, absl::Time>> swept = memory.LastSwept();
    if (!swept.ok()) return swept.status();
    StaleSplit split = SplitStale(*waypoints, *swept, absl::Now(), *scope.stale_after);
    *waypoints = std::move(split.stale);
    fresh = std::move(split.fresh);
    if (waypoints->empty()) {
      v1::ExploreEvent done;
      done.set_done(true);
      done.set_objects_so_far(RememberedCount(memory));
      for (const std::string& w : fresh) done.add_fresh_waypoint_ids(w);
      done.set_message(absl::StrCat("every one of the ", fresh.size(),
                                    " waypoints was swept within ",
                                    Rounded(*scope.stale_after), ": nothing to refresh"));
      progress(done);
      return absl::OkStatus();
    }
  }
  absl::StatusOr<std::vector<std::string>> order = TourOrder(robot, planning, *waypoints);
  if (!order.ok()) return order.status();
  if (absl::Status s = memory.BeginSession(absl::Now()); !s.ok()) return s;

  const double start_distance = robot.distance_walked();
  std::set<int64_t> seen_ids;
  const int known_before = RememberedCount(memory);
  for (size_t k = 0; k < order->size(); ++k) {
    if (cancelled.load()) return absl::CancelledError("exploration cancelled");
    const std::string& waypoint = (*order)[k];
    v1::ExploreEvent event;
    event.set_waypoint_index(static_cast<int>(k) + 1);
    event.set_waypoint_count(static_cast<int>(order->size()));
    event.set_waypoint_id(waypoint);
    if (k == 0)
      for (const std::string& w : fresh) event.add_fresh_waypoint_ids(w);
    if (absl::Status s = robot.NavigateTo(waypoint); !s.ok()) {
      const std::optional<spot::RobotError> kind = spot::RobotErrorOf(s);
      if (kind.has_value() && spot::StopsAllMotion(*kind)) return s;
      event.set_message(
          absl::StrCat("could not reach ", waypoint, ": ", s.message(), " (skipped)"));
      event.set_distance_walked(robot.distance_walked() - start_distance);
      progress(event);
      continue;
    }
    std::vector<RememberedPlace> remembered;
    std::optional<StopObservations> observations;
    if (config.update_memory) {
      absl::StatusOr<std::vector<RememberedPlace>> places =
          RememberedPlaces(memory, config.memory_policy);
      if (!places.ok()) return places.status();
      remembered = *std::move(places);
      observations.emplace(config.visibility);
    }
    absl::StatusOr<int> detections =
        SweepWaypoint(robot, perception, memory, waypoint, config, cancelled, remembered,
                      observations.has_value() ? &*observations : nullptr, &event, &seen_ids);
    if (!detections.ok()) return detections.status();
    if (observations.has_value()) {
      absl::StatusOr<int> checked = CheckUnsettled(robot, perception, config, cancelled,
                                                   remembered, &*observations, &event);
      if (!checked.ok()) return checked.status();
      *detections += *checked;
      if (absl::Status s = ApplySweep(memory, *observations, waypoint, config, &event, &seen_ids);
          !s.ok())
        return s;
    }
    if (absl::Status s = memory.MarkSwept(waypoint, absl::Now()); !s.ok()) return s;
    event.set_objects_so_far(RememberedCount(memory));
    event.set_distance_walked(robot.distance_walked() - start_distance);
    if (event.message().empty()) {
      const v1::MemoryChanges& m = event.memory();
      event.set_message(absl::StrCat(
          "waypoint ", k + 1, " of ", order->size(), " (", waypoint, "): ", *detections,
          " detections, ", event.new_objects_size(), " new objects",
          event.has_memory() ? absl::StrCat(", ", m.moved(), " moved, ", m.missed(), " missed (",
                                            m.gone(), " now gone)")
                             : ""));
    }
    progress(event);
  }
  (void)robot.Stow();
  v1::ExploreEvent done;
  done.set_done(true);
  done.set_waypoint_count(static_cast<int>(order->size()));
  done.set_waypoint_index(static_cast<int>(order->size()));
  done.set_objects_so_far(RememberedCount(memory));
  done.set_distance_walked(robot.distance_walked() - start_distance);
  done.set_message(absl::StrCat(
      "explored ", order->size(), " waypoints: ", seen_ids.size(), " objects seen, ",
      done.objects_so_far() - known_before, " new",
      fresh.empty() ? ""
                    : absl::StrCat("; ", fresh.size(), " swept within ",
                                   Rounded(*scope.stale_after), " left out")));
  progress(done);
  return absl::OkStatus();
}

}  // namespace losae::orchestrator
