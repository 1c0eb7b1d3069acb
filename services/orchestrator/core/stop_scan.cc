#include "services/orchestrator/core/stop_scan.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <memory>
#include <numeric>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/geometry/pose_v1.h"
#include "common/spot_client/robot_error.h"

namespace losae::orchestrator {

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

void ObserveFrame(const v1::DetectRequest& frame, const v1::DetectResponse& detected,
                const std::vector<RememberedPlace>& remembered, StopObservations* observations) {
  FrameGeometry geometry;
  geometry.map_T_camera = geometry::PoseFromV1(frame.camera_pose());
  geometry.fx = frame.intrinsics().fx();
  geometry.fy = frame.intrinsics().fy();
  geometry.cx = frame.intrinsics().cx();
  geometry.cy = frame.intrinsics().cy();
  geometry.width = frame.intrinsics().width();
  geometry.height = frame.intrinsics().height();
  const v1::DepthImage& depth = frame.depth();
  if (depth.rows() > 0 && depth.cols() > 0 && depth.depth_scale() > 0 &&
      depth.data().size() == static_cast<size_t>(depth.rows()) * depth.cols() * 2) {
    geometry.depth_m = [&depth](int u, int v) -> std::optional<double> {
      if (u < 0 || v < 0 || u >= depth.cols() || v >= depth.rows()) return std::nullopt;
      const size_t at = (static_cast<size_t>(v) * depth.cols() + u) * 2;
      const auto low = static_cast<unsigned char>(depth.data()[at]);
      const auto high = static_cast<unsigned char>(depth.data()[at + 1]);
      const int value = low | (high << 8);
      if (value == 0) return std::nullopt;
      return value / depth.depth_scale();
    };
  }
  std::vector<ObjectSighting> seen;
  for (const v1::Detection& d : detected.detections()) {
    if (!d.has_position()) continue;
    seen.push_back({d.label(),
                    {d.position_map().x(), d.position_map().y(), d.position_map().z()},
                    d.confidence(),
                    geometry.map_T_camera});
  }
  observations->AddFrame(geometry, seen, remembered);
}

namespace {

// Each detection's crop; the target's with the frame around it too (only the target's: the
// pictures cost bytes on every frame).
void AskForPictures(const ScanRequest& request, v1::DetectRequest* capture) {
  capture->set_crop_jpeg_max_bytes(request.crop_jpeg_max_bytes);
  if (request.crop_jpeg_max_bytes > 0) capture->add_context_jpeg_labels(request.target_label);
}

// Keeps one detection in flight while the robot aims and captures the next frame: the capture
// (robot) and the detection (perception) of consecutive frames overlap instead of taking turns.
class DetectionPipeline {
 public:
  DetectionPipeline(PerceptionClient* perception, v1::StopResult* result,
                    const ScanRequest* request, StopObservations* observations)
      : perception_(perception), result_(result), request_(request), observations_(observations) {}
  DetectionPipeline(const DetectionPipeline&) = delete;
  DetectionPipeline& operator=(const DetectionPipeline&) = delete;
  ~DetectionPipeline() {
    if (pending_.valid()) pending_.wait();
  }
  // Whether frames were sent and perception answered none of them.
  bool Unanswered() const { return failed_ > 0 && answered_ == 0; }
  int answered() const { return answered_; }

  // Starts detecting `capture`; returns the previous frame's target detection, if it had one (the
  // new frame is then left unread).
  // `every_label`: what else the frame shows stands by as others() (a look round's).
  std::optional<v1::Detection> Submit(v1::DetectRequest capture, v1::DetectRequest* found_view,
                                      bool every_label) {
    std::optional<v1::Detection> previous = Drain(found_view);
    if (previous) return previous;
    pending_every_label_ = every_label;
    pending_capture_ = std::make_unique<v1::DetectRequest>(std::move(capture));
    pending_ = std::async(std::launch::async,
                          [perception = perception_, request = pending_capture_.get()] {
                            return perception->Detect(*request);
                          });
    return std::nullopt;
  }

  // Positioned detections of other objects (frames taken with every label).
  const std::vector<geometry::Vec3>& others() const { return others_; }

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
    if (request_->observe_memory)
      ObserveFrame(*pending_capture_, *detected, request_->memory, observations_);
    for (const v1::Detection& d : detected->detections()) {
      // The stop's record keeps the detection, not its picture (the find keeps that).
      v1::Detection* kept = result_->add_detections();
      *kept = d;
      kept->clear_crop_jpeg();
      kept->clear_context_jpeg();
      if (!d.has_position()) continue;
      const geometry::Vec3 at = {d.position_map().x(), d.position_map().y(), d.position_map().z()};
      // A candidate a second look rejected is what it was then: not the target.
      if (d.label() == request_->target_label &&
          !search::Rejected(request_->confirmation, request_->rejected, at)) {
        *found_view = std::move(*pending_capture_);
        return d;
      }
      if (pending_every_label_) others_.push_back(at);
    }
    return std::nullopt;
  }

 private:

  PerceptionClient* perception_;
  v1::StopResult* result_;
  const ScanRequest* request_;
  StopObservations* observations_;
  std::vector<geometry::Vec3> others_;
  bool pending_every_label_ = false;
  int answered_ = 0, failed_ = 0;
  std::unique_ptr<v1::DetectRequest> pending_capture_;
  std::future<absl::StatusOr<v1::DetectResponse>> pending_;
};

// One scan's execution: the looks at each object, from the waypoint and then from beside it.
class Scanner {
 public:
  Scanner(RobotSession& robot, PerceptionClient& perception, const ScanRequest& request,
          const std::atomic<bool>& cancelled, v1::StopResult* record, ScanOutcome* out)
      : robot_(robot),
        request_(request),
        cancelled_(cancelled),
        record_(record),
        out_(out),
        pipeline_(&perception, record, &request, &out->observations) {}
  ~Scanner() {
    out_->perception_unanswered = pipeline_.Unanswered();
    out_->images_read = pipeline_.answered();
  }

  std::optional<v1::Detection> Run() {
    const std::vector<geometry::Vec3>& objects = request_.objects;
    // Where each object was looked at from: its side views go round from that line of sight.
    std::vector<std::optional<geometry::Vec3>> looked_from(objects.size());
    if (request_.from_waypoint) {
      std::vector<size_t> order(objects.size());
      std::iota(order.begin(), order.end(), 0);
      if (const std::optional<spot::Pose2> body = robot_.LastPose();
          request_.looks.face_objects && body.has_value())
        order = search::FacingOrder(objects, {body->x, body->y, 0}, body->yaw);
      for (size_t i : order) {
        std::optional<v1::Detection> found;
        if (WalkNearFirst(objects[i], &looked_from[i], &found)) return found;
        if (std::optional<v1::Detection> d = Look(objects[i], looked_from[i])) return d;
      }
      // What lies by an object near the robot may be round its side, outside those views (a look
      // round's near ring holds it anyway).
      if (!request_.look_around) {
        if (absl::StatusOr<geometry::Vec3> standing = robot_.Position(); standing.ok()) {
          if (std::optional<v1::Detection> d =
                  Take(search::PlanNeighbourhoodLooks(request_.looks, *standing, objects)))
            return d;
        }
      }
    }
    std::optional<geometry::Vec3> around_from;
    if (request_.look_around) {
      // Something may have been moved here: the views all round the robot, every label read.
      if (absl::StatusOr<geometry::Vec3> standing = robot_.Position(); standing.ok()) {
        around_from = *standing;
        if (std::optional<v1::Detection> d =
                Take(search::PlanLookAround(request_.looks, *standing), /*every_label=*/true))
          return d;
      }
    }
    // Every frame is read before the robot walks anywhere: the target may be in the last one.
    if (std::optional<v1::Detection> d = Drain()) return d;
    if (around_from.has_value()) {
      // What the look round saw that nothing remembered stands by (it was moved here) may hide
      // the target as a remembered object would: it is looked at from beside too.
      for (const geometry::Vec3& object : NewObjects(*around_from)) {
        for (const geometry::Vec3& viewpoint :
             search::SideViewpoints(request_.looks, object, *around_from)) {
          if (cancelled_.load()) return std::nullopt;
          if (absl::Status s = robot_.WalkNear(viewpoint, 0.0); !s.ok()) {
            if (RobotStopped(s)) return std::nullopt;
            continue;
          }
          if (std::optional<v1::Detection> d = Look(object)) return d;
          if (std::optional<v1::Detection> d = Drain()) return d;
        }
      }
    }
    if (!request_.side_views || !(request_.looks.side_view_distance_m > 0)) return std::nullopt;
    // Not in sight from the waypoint: the remembered object itself may hide it. Look again from
    // the side, a step off the line of sight.
    for (size_t i = 0; i < objects.size(); ++i) {
      if (!SideViewOf(objects[i])) continue;
      absl::StatusOr<geometry::Vec3> from = robot_.Position();
      if (!from.ok() || cancelled_.load()) break;
      if (looked_from[i].has_value()) from = *looked_from[i];
      for (const geometry::Vec3& viewpoint : search::SideViewpoints(request_.looks, objects[i], *from)) {
        if (absl::Status s = robot_.WalkNear(viewpoint, 0.0); !s.ok()) {
          if (RobotStopped(s)) return std::nullopt;
          continue;
        }
        if (std::optional<v1::Detection> d = Look(objects[i])) return d;
        if (std::optional<v1::Detection> d = Drain()) return d;
      }
    }
    return std::nullopt;
  }

 private:
  std::optional<v1::Detection> Drain() { return pipeline_.Drain(&out_->found_view); }

  bool SideViewOf(const geometry::Vec3& object) const {
    const std::vector<geometry::Vec3>& only = request_.side_view_objects;
    return only.empty() || std::any_of(only.begin(), only.end(), [&](const geometry::Vec3& o) {
             return o.x == object.x && o.y == object.y && o.z == object.z;
           });
  }

  // The objects the frames so far showed within kNewObjectWithinM of `from`, none of them within
  // kSameObjectM of a remembered one (at this stop or any other) or of another, nearest first, at
  // most kNewObjectsLookedAt.
  std::vector<geometry::Vec3> NewObjects(const geometry::Vec3& from) const {
    constexpr double kSameObjectM = 0.5;
    constexpr size_t kNewObjectsLookedAt = 3;
    // Farther, it stands by another waypoint, whose own look round comes to it.
    constexpr double kNewObjectWithinM = 4.0;
    const auto near = [](const geometry::Vec3& a, const geometry::Vec3& b) {
      return std::hypot(a.x - b.x, a.y - b.y) < kSameObjectM;
    };
    std::vector<geometry::Vec3> found;
    for (const geometry::Vec3& seen : pipeline_.others()) {
      if (std::hypot(seen.x - from.x, seen.y - from.y) > kNewObjectWithinM) continue;
      const auto same = [&](const geometry::Vec3& o) { return near(o, seen); };
      if (std::any_of(request_.objects.begin(), request_.objects.end(), same) ||
          std::any_of(request_.remembered.begin(), request_.remembered.end(), same) ||
          std::any_of(found.begin(), found.end(), same))
        continue;
      found.push_back(seen);
    }
    std::sort(found.begin(), found.end(), [&](const geometry::Vec3& a, const geometry::Vec3& b) {
      return std::hypot(a.x - from.x, a.y - from.y) < std::hypot(b.x - from.x, b.y - from.y);
    });
    if (found.size() > kNewObjectsLookedAt) found.resize(kNewObjectsLookedAt);
    return found;
  }

  // Whether a failed motion or look means the robot stopped (estop, lease, localization): the scan
  // ends and the episode learns why; any other failure only skips that view.
  bool RobotStopped(const absl::Status& s) {
    if (!RobotStopReason(s).has_value()) return false;
    out_->robot_stopped = s;
    return true;
  }

  // With LookGeometry::within_m, walks nearer to `object` first (the frames so far are read
  // before the robot walks on: the target may be in them); `standing` gets where it looks from.
  // True when the scan ends here, with `found` when a frame showed the target.
  bool WalkNearFirst(const geometry::Vec3& object, std::optional<geometry::Vec3>* standing,
                     std::optional<v1::Detection>* found) {
    absl::StatusOr<geometry::Vec3> position = robot_.Position();
    if (position.ok() && search::WalkNearFirst(request_.looks, object, *position)) {
      if ((*found = Drain())) return true;
      if (cancelled_.load()) return true;
      // Not reached: it is looked at from where the robot stands.
      if (absl::Status s = robot_.WalkNear(object, request_.looks.within_m);
          !s.ok() && RobotStopped(s)) {
        return true;
      }
      position = robot_.Position();
    }
    if (position.ok()) *standing = *position;
    return false;
  }

  // Looks at `object` (and around it) from `standing` (read from the robot when not known, as
  // after a side view's walk); returns the target's detection with a position once one of the
  // frames so far shows it. The last frame may still be in flight.
  std::optional<v1::Detection> Look(const geometry::Vec3& object,
                                    std::optional<geometry::Vec3> standing = std::nullopt) {
    if (!standing.has_value()) {
      if (absl::StatusOr<geometry::Vec3> position = robot_.Position(); position.ok())
        standing = *position;
    }
    if (request_.looks.face_objects) {
      if (absl::Status s = FaceAlongSightOf(object); !s.ok() && RobotStopped(s)) return Drain();
    }
    return Take(search::PlanLooks(request_.looks, object, standing));
  }

  // Takes each view and sends its frame to perception; the target's detection once a frame shows
  // it (the last frame may still be in flight).
  std::optional<v1::Detection> Take(const std::vector<search::Look>& views,
                                    bool every_label = false) {
    for (const search::Look& look : views) {
      if (cancelled_.load()) return Drain();
      ++out_->views;
      if (absl::Status s = robot_.LookAt(look.aim, look.yaw_offset, false, look.sideways_m,
                                         look.hand_height_m);
          !s.ok()) {
        if (RobotStopped(s)) return Drain();
        out_->view_error = s;
        record_->set_skip_reason(absl::StrCat("a look failed: ", s.message()));
        continue;
      }
      absl::StatusOr<v1::DetectRequest> capture = robot_.Capture();
      if (!capture.ok()) {
        out_->view_error = capture.status();
        record_->set_skip_reason(absl::StrCat("a capture failed: ", capture.status().message()));
        continue;
      }
      ++out_->images;
      capture->set_min_confidence(request_.min_confidence);
      // Every label: perception then reports what else stands here too (the target is still told
      // apart by its label).
      if (!every_label && !request_.observe_memory) capture->add_labels(request_.target_label);
      AskForPictures(request_, &*capture);
      if (std::optional<v1::Detection> d =
              pipeline_.Submit(*std::move(capture), &out_->found_view, every_label))
        return d;
    }
    return std::nullopt;
  }

  // Turns the body in place to face `aim` unless it nearly does (LookGeometry::face_objects):
  // the views then stand where the look geometry reckons them (HiddenShare: the waypoint,
  // ± parallax_m), whichever way the robot came.
  absl::Status FaceAlongSightOf(const geometry::Vec3& aim) {
    constexpr double kFacingWithinRad = 0.4;  // the hand's 0.2 m then shifts the views < 8 cm
    const std::optional<spot::Pose2> body = robot_.LastPose();
    if (!body.has_value()) return absl::OkStatus();
    const double bearing = std::atan2(aim.y - body->y, aim.x - body->x);
    if (std::abs(std::remainder(bearing - body->yaw, 2 * M_PI)) <= kFacingWithinRad)
      return absl::OkStatus();
    return robot_.TurnTo(bearing);
  }

  RobotSession& robot_;
  const ScanRequest& request_;
  const std::atomic<bool>& cancelled_;
  v1::StopResult* record_;
  ScanOutcome* out_;
  DetectionPipeline pipeline_;
};

}  // namespace

namespace {

// The frames of one viewpoint of a confirmation: how many showed the target at the candidate's
// place, and how many showed something else there (a look-alike read right from close).
struct ViewTally {
  int seen = 0;
  int other = 0;
};

// Walks to `view` (when given) facing the candidate at `at` — the hand, ahead of the body, is then
// on the line it was seen along (a walk ends facing the way it went) — and reads frames of every
// label until the candidate is confirmed or cannot be any more.
ViewTally LookAgain(RobotSession& robot, PerceptionClient& perception, const ScanRequest& request,
                    const geometry::Vec3& at, const std::optional<search::ConfirmationView>& view,
                    const std::atomic<bool>& cancelled, ConfirmOutcome* out) {
  const search::ConfirmationConfig& config = request.confirmation;
  ViewTally tally;
  std::optional<double> hand_height;  // unset: the scan's own
  const geometry::Vec3 aim = view.has_value() && view->aim.has_value() ? *view->aim : at;
  if (view.has_value()) hand_height = view->hand_height_m;
  if (view.has_value() && view->walk) {
    absl::Status s = robot.WalkNear(view->body, 0.0);
    if (s.ok()) s = robot.TurnTo(std::atan2(at.y - view->body.y, at.x - view->body.x));
    if (!s.ok() && RobotStopReason(s).has_value()) {
      out->robot_stopped = s;
      return tally;
    }
    // Not reached or not turned (in the way, off the map): looked at from where it stands.
  }
  for (int frame = 0; frame < config.frames && !cancelled.load(); ++frame) {
    // Decided: enough frames showed it, or too few are left to.
    if (tally.seen >= config.needed || tally.seen + (config.frames - frame) < config.needed) break;
    const bool placed = view.has_value() && view->camera.has_value() && !view->walk;
    if (absl::Status s = placed ? robot.LookFrom(*view->camera, aim)
                                : robot.LookAt(aim, 0, false, 0, hand_height);
        !s.ok()) {
      if (RobotStopReason(s).has_value()) {
        out->robot_stopped = s;
        return tally;
      }
      out->why_not = absl::StrCat("the second look failed: ", s.message());
      continue;
    }
    absl::StatusOr<v1::DetectRequest> capture = robot.Capture();
    if (!capture.ok()) {
      out->why_not =
          absl::StrCat("the second look's capture failed: ", capture.status().message());
      continue;
    }
    capture->set_min_confidence(request.min_confidence);  // every label: what else is there
    AskForPictures(request, &*capture);
    absl::StatusOr<v1::DetectResponse> detected = perception.Detect(*capture);
    if (!detected.ok()) {
      out->why_not = absl::StrCat("the second look was not read: ", detected.status().message());
      continue;
    }
    ++out->frames_read;
    bool there = false, other = false;
    for (const v1::Detection& d : detected->detections()) {
      if (!d.has_position()) continue;
      const geometry::Vec3 p = {d.position_map().x(), d.position_map().y(), d.position_map().z()};
      if (d.label() != request.target_label) {
        other = other || search::SameThing(config, at, p);
        continue;
      }
      if (!search::SamePlace(config, at, p)) continue;
      there = true;
      // The latest look's detection and frame stand for the find.
      out->confirmed = d;
      out->view = *capture;
    }
    tally.seen += there;
    tally.other += other && !there;
  }
  return tally;
}

}  // namespace

ConfirmOutcome ConfirmDetection(RobotSession& robot, PerceptionClient& perception,
                                const ScanRequest& request, const v1::Detection& candidate,
                                const v1::DetectRequest& first_view,
                                const std::atomic<bool>& cancelled) {
  ConfirmOutcome out;
  const search::ConfirmationConfig& config = request.confirmation;
  const geometry::Vec3 at = {candidate.position_map().x(), candidate.position_map().y(),
                             candidate.position_map().z()};
  const geometry::Vec3 seen_from = {first_view.camera_pose().position().x(),
                                    first_view.camera_pose().position().y(),
                                    first_view.camera_pose().position().z()};
  const std::optional<search::ConfirmationView> closer =
      search::ConfirmationViewpoint(config, seen_from, at);
  ViewTally tally = LookAgain(robot, perception, request, at, closer, cancelled, &out);
  const int read_closer = out.frames_read;
  // Nothing at all there from closer, not even something else: hidden from there (under or
  // behind what stands beside it), or never there (a stray misread). Looked at again from where
  // it was first seen: a stray misread does not come back; what the first look saw, it sees again.
  if (out.robot_stopped.ok() && tally.seen < config.needed && tally.other == 0 &&
      read_closer > 0 && !cancelled.load()) {
    // The very view it was first seen in (what it showed once it shows again): from where the
    // robot stands when it was seen about this close already (it has not moved since), else from
    // back where it was seen from.
    const geometry::Se3 first_camera = geometry::PoseFromV1(first_view.camera_pose());
    const geometry::Vec3 ahead = first_camera.Apply({0, 0, 1});
    const geometry::Vec3 forward = {ahead.x - first_camera.t.x, ahead.y - first_camera.t.y,
                                    ahead.z - first_camera.t.z};
    search::ConfirmationView first = search::SameViewAgain(seen_from, forward);
    if (closer.has_value()) {
      // Back where it was seen from, the same view: the body behind the first camera, the hand at
      // its usual place ahead of it, where that camera was.
      first.body = search::ViewFrom(config, seen_from, at).body;
      first.walk = true;
      first.camera.reset();
    }
    tally = LookAgain(robot, perception, request, at, first, cancelled, &out);
  }
  if (!out.robot_stopped.ok() || tally.seen >= config.needed) return out;
  out.confirmed.reset();
  if (out.frames_read > 0) {
    out.why_not = absl::StrCat("seen there again in ", tally.seen, " of ",
                               out.frames_read - (out.frames_read > read_closer ? read_closer : 0),
                               " frames",
                               out.frames_read > read_closer ? " from where it was first seen"
                               : closer.has_value()          ? " from closer"
                                                             : " from where it stands",
                               " (", config.needed, " needed)",
                               tally.other > 0 ? "; something else stands there" : "");
  }
  return out;
}

ScanOutcome ScanStop(RobotSession& robot, PerceptionClient& perception, const ScanRequest& request,
                     const std::atomic<bool>& cancelled, v1::StopResult* record) {
  ScanOutcome outcome;
  {
    Scanner scanner(robot, perception, request, cancelled, record, &outcome);
    outcome.found = scanner.Run();
  }  // the scanner's pipeline is drained and its perception record kept
  record->set_views(outcome.views);
  record->set_images(outcome.images);
  record->set_images_read(outcome.images_read);
  return outcome;
}

}  // namespace losae::orchestrator
