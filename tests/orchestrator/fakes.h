// Fakes of the robot and of the services the orchestrator calls, faithful enough for its episode
// state machine and its service: a line of four waypoints, a scorer of fixed probabilities, a
// planner by descending mass and a detector that sees the target from near its waypoint.
#ifndef LOSAE_TESTS_ORCHESTRATOR_FAKES_H_
#define LOSAE_TESTS_ORCHESTRATOR_FAKES_H_

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/time/clock.h"
#include "common/geometry/se3.h"
#include "common/spot_client/robot.h"
#include "common/spot_client/robot_error.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/object_memory.h"

namespace losae::orchestrator::fakes {

// A line of four waypoints, 5 m apart: w0 — w1 — w2 — w3.
class FakeRobot final : public spot::Robot {
 public:
  absl::Status Connect() override {
    ++connects;
    if (connect_fails) return absl::UnavailableError("robot: connection refused");
    lease_lost = false;
    logged_out = false;
    if (fiducial_in_view) lost = false;
    return absl::OkStatus();
  }
  absl::Status Reacquire() override {
    ++reacquires;
    if (lease_held_elsewhere) return spot::MakeRobotError(spot::RobotError::kLeaseLost, "held");
    lease_lost = false;
    return absl::OkStatus();
  }
  absl::Status Relocalize() override {
    ++relocalizations;
    if (!fiducial_in_view) return spot::MakeRobotError(spot::RobotError::kNotLocalized, "no fiducial");
    lost = false;
    return absl::OkStatus();
  }
  absl::Status PowerOnAndStand() override {
    ++power_ons;
    rebooted = false;
    return absl::OkStatus();
  }
  absl::Status NavigateTo(
      const std::string& id,
      const std::function<void(const spot::NavigationProgress&)>& progress) override {
    // As the real client reports them: by kind, in words that name neither.
    if (estop) return spot::MakeRobotError(spot::RobotError::kEstopped, "motors cut");
    if (logged_out) return spot::MakeRobotError(spot::RobotError::kUnauthenticated, "token expired");
    if (lease_lost) return spot::MakeRobotError(spot::RobotError::kLeaseLost, "STATUS_REVOKED");
    if (dies_on_first_walk) unreachable = true;
    if (unreachable) return Unreachable();
    if (fail_navigation_to.count(id) && fail_navigation_to[id]-- > 0)
      return absl::AbortedError("path blocked");
    const double goal = 5.0 * (id[1] - '0');
    // Along the line in half-metre steps, with feedback after each, as GraphNav's is polled.
    if (step_time > absl::ZeroDuration()) {
      const double direction = goal > pose.x ? 1.0 : -1.0;
      while (std::abs(goal - pose.x) > 1e-9) {
        absl::SleepFor(step_time);
        pose.x = std::abs(goal - pose.x) <= 0.5 ? goal : pose.x + 0.5 * direction;
        spot::NavigationProgress p;
        p.remaining_m = std::abs(goal - pose.x);
        for (int w = static_cast<int>(std::round(pose.x / 5.0 + direction * 0.49));
             direction * (w * 5.0 - goal) <= 1e-9; w += static_cast<int>(direction)) {
          p.remaining_route.push_back("w" + std::to_string(w));
        }
        if (progress) progress(p);
      }
    }
    pose = {goal, 0, arrival_yaw};
    if (id == lose_localization_at) lost = true;
    if (id == reboot_at) {
      reboot_at.clear();  // once
      logged_out = lost = rebooted = true;
    }
    return absl::OkStatus();
  }
  absl::Status WalkTo(const spot::Pose2& goal) override {
    pose = goal;
    return absl::OkStatus();
  }
  absl::StatusOr<spot::RobotStatus> Status() override {
    if (logged_out) return spot::MakeRobotError(spot::RobotError::kUnauthenticated, "token expired");
    if (unreachable) return Unreachable();
    spot::RobotStatus s;
    s.motors_on = !rebooted;
    s.localized = !lost;
    s.map_pose = pose;
    s.odom_pose = pose;
    return s;
  }
  absl::StatusOr<spot::RobotMap> DownloadMap() override {
    spot::RobotMap map;
    for (int i = 0; i < 4; ++i) map.waypoints.push_back({"w" + std::to_string(i), "", 5.0 * i, 0});
    for (int i = 0; i < 3; ++i)
      map.edges.push_back({"w" + std::to_string(i), "w" + std::to_string(i + 1), 5.0});
    return map;
  }
  absl::Status SetHandPose(const geometry::Se3& body_T_hand) override {
    hand = body_T_hand;
    hands.push_back(body_T_hand);
    return absl::OkStatus();
  }
  absl::StatusOr<spot::CameraImage> Capture() override {
    if (camera_broken) return absl::InternalError("hand camera: no frame");
    spot::CameraImage image;
    image.width = image.height = 2;
    image.rgb.assign(12, 0);
    image.depth_mm.assign(4, 0);
    image.fx = image.fy = 1;
    image.odom_T_camera = geometry::Se3::FromYaw(pose.x, pose.y, 0, pose.yaw) * hand;
    return image;
  }
  absl::Status GraspAtPixel(double, double) override {
    ++grasps;
    return absl::OkStatus();
  }
  absl::Status Stow() override { return absl::OkStatus(); }
  absl::Status Carry() override { return absl::OkStatus(); }
  absl::Status Release() override {
    ++releases;
    return absl::OkStatus();
  }
  absl::Status PowerOff() override { return absl::OkStatus(); }
  absl::Status Disconnect() override { return absl::OkStatus(); }

  spot::Pose2 pose;
  double arrival_yaw = 0;  // the heading a walk to a waypoint ends in
  geometry::Se3 hand;  // body_T_hand: where the camera is
  std::vector<geometry::Se3> hands;  // every hand pose set, in order
  absl::Duration step_time = absl::ZeroDuration();  // per half metre walked; 0: at once
  bool estop = false;
  bool lease_lost = false;
  bool lease_held_elsewhere = false;
  std::string lose_localization_at;  // GraphNav loses the robot on arriving here
  bool lost = false;
  bool fiducial_in_view = true;  // Relocalize (and Connect) find one
  std::string reboot_at;  // the robot reboots on arriving here (once): logged out, lost, motors off
  bool logged_out = false;
  bool rebooted = false;
  bool connect_fails = false;
  bool camera_broken = false;    // every capture fails
  // The robot's process dies as it is sent on its first walk: nothing answers from then on.
  bool dies_on_first_walk = false;
  bool unreachable = false;
  static absl::Status Unreachable() {
    return spot::MakeRobotError(spot::RobotError::kUnavailable, "robot: connection refused");
  }
  std::map<std::string, int> fail_navigation_to;
  int connects = 0;
  int reacquires = 0;
  int relocalizations = 0;
  int power_ons = 0;
  int grasps = 0;
  int releases = 0;
};

class FakeReasoning final : public ReasoningClient {
 public:
  absl::StatusOr<v1::ScoreObjectsResponse> ScoreObjects(const v1::ScoreObjectsRequest& r) override {
    if (down) return absl::UnavailableError("reasoning: connection refused");
    v1::ScoreObjectsResponse response;
    for (const std::string& label : r.seen_labels()) {
      v1::ScoredObject* s = response.add_scores();
      s->set_label(label);
      s->set_probability(scores.count(label) ? scores[label] : 0.0);
    }
    return response;
  }
  absl::StatusOr<v1::ScoreRoomsResponse> ScoreRooms(const v1::ScoreRoomsRequest&) override {
    return v1::ScoreRoomsResponse();
  }
  absl::StatusOr<v1::SimilarityResponse> Similarity(const v1::SimilarityRequest&) override {
    return v1::SimilarityResponse();
  }
  // As reasoning answers for a text written as the detector names its label, up to case and
  // surrounding white space (no plurals, synonyms or suggestions: those need WordNet).
  absl::StatusOr<v1::ResolveLabelResponse> ResolveLabel(const v1::ResolveLabelRequest& r) override {
    if (down) return absl::UnavailableError("reasoning: connection refused");
    v1::ResolveLabelResponse response;
    const std::string wanted = absl::AsciiStrToLower(absl::StripAsciiWhitespace(r.text()));
    for (const std::string& label : r.known_labels()) {
      if (absl::AsciiStrToLower(label) != wanted) continue;
      response.set_resolved_label(label);
      response.set_match(label == r.text() ? v1::LABEL_MATCH_EXACT : v1::LABEL_MATCH_NORMALIZED);
      break;
    }
    return response;
  }
  std::map<std::string, double> scores;
  bool down = false;
};

// Stops in descending probability, as hottest_waypoint would.
class FakePlanning final : public PlanningClient {
 public:
  absl::StatusOr<v1::PlanSearchResponse> PlanSearch(const v1::PlanSearchRequest& r) override {
    ++calls;
    std::map<std::string, double> mass;
    double total = 0;
    for (const v1::ScoredObject& o : r.objects()) {
      mass[o.waypoint_id()] += o.probability();
      total += o.probability();
    }
    std::vector<std::pair<double, std::string>> order;
    for (const auto& [w, m] : mass) order.push_back({-m, w});
    std::sort(order.begin(), order.end());
    v1::PlanSearchResponse plan;
    plan.set_objective(r.objective());
    for (const auto& [m, w] : order) {
      v1::PlannedStop* stop = plan.add_stops();
      stop->set_waypoint_id(w);
      stop->set_score(-m / total);  // normalised s(w), as the planning service gives it
    }
    return plan;
  }
  int calls = 0;
};

// Sees the target in a frame taken at its waypoint (from where the camera was, as perception
// would: detection runs while the robot already moves on).
class FakePerception final : public PerceptionClient {
 public:
  std::string target_label = "nails";
  // An object nothing remembers, reported by frames that ask for every label.
  std::optional<geometry::Vec3> moved_object;
  absl::StatusOr<v1::DetectResponse> Detect(const v1::DetectRequest& r) override {
    if (down) return absl::UnavailableError("perception at 127.0.0.1:50052: down");
    v1::DetectResponse response;
    cameras.push_back({r.camera_pose().position().x(), r.camera_pose().position().y(), 0});
    const double dx = target_waypoint.size() > 1
                          ? r.camera_pose().position().x() - 5.0 * (target_waypoint[1] - '0')
                          : 1e9;
    const double dy = r.camera_pose().position().y();
    // Hidden: behind the remembered object, out of sight from where the hand reaches at the
    // waypoint; or out of sight from anywhere within 0.2 m of the line from the waypoint through
    // that object.
    bool in_sight = !hidden_from_waypoint || std::hypot(dx, dy) > 0.7;
    const double ox = 0.8, oy = 0.3;  // the remembered object, from its waypoint
    // How far right of the line from the waypoint through it the camera stands (left: < 0).
    const double right_of_line = (dx * oy - dy * ox) / std::hypot(ox, oy);
    if (hidden_on_line) in_sight = std::abs(right_of_line) >= 0.2;
    if (seen_right_of_line_m.has_value()) in_sight = right_of_line >= *seen_right_of_line_m;
    const double to_moved =
        moved_object.has_value()
            ? std::hypot(r.camera_pose().position().x() - moved_object->x,
                         r.camera_pose().position().y() - moved_object->y)
            : 0;
    if (moved_object.has_value() && r.labels_size() == 0 && to_moved < 3.0) {
      v1::Detection* d = response.add_detections();
      d->set_label("drill");
      d->set_confidence(0.9);
      d->set_has_position(true);
      d->mutable_position_map()->set_x(moved_object->x);
      d->mutable_position_map()->set_y(moved_object->y);
      d->mutable_position_map()->set_z(moved_object->z);
    }
    // A misread: the remembered object at `misread_waypoint` taken for the target, by the next
    // `misreads_left` frames that look for it from nearby.
    if (misreads_left > 0 && r.labels_size() > 0 && misread_waypoint.size() > 1 &&
        std::abs(r.camera_pose().position().x() - 5.0 * (misread_waypoint[1] - '0')) < 2.0) {
      --misreads_left;
      v1::Detection* d = response.add_detections();
      d->set_label(r.labels(0));
      d->set_confidence(0.9);
      d->set_has_position(true);
      d->mutable_position_map()->set_x(5.0 * (misread_waypoint[1] - '0') + 0.8);
      d->mutable_position_map()->set_y(0.3);
    }
    const geometry::Vec3 camera = {r.camera_pose().position().x(), r.camera_pose().position().y(), 0};
    if (box_beside_target && !target_waypoint.empty() && std::abs(dx) < 2.0) {
      // Seen only from where it was first seen; every other view sees the box beside it.
      if (!first_seen_from.has_value()) first_seen_from = camera;
      in_sight = in_sight && std::hypot(camera.x - first_seen_from->x,
                                        camera.y - first_seen_from->y) < 0.3;
      if (r.labels_size() == 0) {
        v1::Detection* d = response.add_detections();
        d->set_label("crate");
        d->set_confidence(0.9);
        d->set_has_position(true);
        d->mutable_position_map()->set_x(5.0 * (target_waypoint[1] - '0') + 0.8 + 0.15);
        d->mutable_position_map()->set_y(0.3);
      }
    }
    if (!target_waypoint.empty() && std::abs(dx) < 2.0 && in_sight && blind_after_first_sight > 0) {
      // The first frame that shows the target does; the next `blind_after_first_sight` do not.
      if (!blind_left.has_value()) {
        blind_left = blind_after_first_sight;
      } else if (*blind_left > 0) {
        --*blind_left;
        in_sight = false;
      }
    }
    if (!target_waypoint.empty() && std::abs(dx) < 2.0 && in_sight) {
      v1::Detection* d = response.add_detections();
      // A frame asked for every label: the target is what this fake places.
      d->set_label(r.labels_size() > 0 ? r.labels(0) : target_label);
      d->set_confidence(0.95);
      d->set_has_position(true);
      d->mutable_position_map()->set_x(5.0 * (target_waypoint[1] - '0') + 0.8);
      d->mutable_position_map()->set_y(0.3);
      d->mutable_box()->set_x_max(1);
      d->mutable_box()->set_y_max(1);
    }
    return response;
  }
  absl::StatusOr<v1::SegmentAndGraspResponse> SegmentAndGrasp(
      const v1::SegmentAndGraspRequest&) override {
    v1::SegmentAndGraspResponse response;
    response.set_grasp_found(true);
    response.mutable_grasp()->set_pixel_x(1);
    return response;
  }
  absl::StatusOr<v1::ListLabelsResponse> ListLabels() override {
    if (down) return absl::UnavailableError("perception at 127.0.0.1:50052: down");
    v1::ListLabelsResponse response;
    response.set_detector("fake detector");
    for (const std::string& label : labels) response.add_labels(label);
    return response;
  }
  std::vector<std::string> labels;  // what the detector knows
  bool down = false;  // every Detect fails, as with the service killed
  std::vector<geometry::Vec3> cameras;  // where each frame was taken (map, ground plane)
  std::string target_waypoint;
  std::string misread_waypoint;
  int misreads_left = 0;
  bool hidden_from_waypoint = false;
  bool hidden_on_line = false;
  // Behind the remembered object and a little to its right: in sight only from cameras at least
  // this far to the right of the line from the waypoint through it.
  std::optional<double> seen_right_of_line_m;
  // A crate 0.15 m beside the target, seen by frames of every label; the target itself shows only
  // to cameras within 0.3 m of the first that saw it (the crate hides it from other sides).
  bool box_beside_target = false;
  // After the first frame that shows the target, this many frames in a row do not (a second look
  // that cannot see it), then every frame in sight does again.
  int blind_after_first_sight = 0;
  std::optional<int> blind_left;
  std::optional<geometry::Vec3> first_seen_from;
};

// What the line's farm remembers: a hammer at w1, a bucket at w2, a hose at w3, each 0.8 m along
// and 0.3 m beside its waypoint (the robot stands at w0).
inline absl::Status RememberTheLine(ObjectMemory& memory) {
  for (auto [label, w] : std::vector<std::pair<const char*, const char*>>{
           {"hammer", "w1"}, {"bucket", "w2"}, {"hose", "w3"}}) {
    Sighting s;
    s.label = label;
    s.waypoint_id = w;
    s.position = {5.0 * (w[1] - '0') + 0.8, 0.3, 0.5};
    s.time = absl::Now();
    if (absl::Status recorded = memory.Record(s, 0.4).status(); !recorded.ok()) return recorded;
  }
  return absl::OkStatus();
}

}  // namespace losae::orchestrator::fakes

#endif  // LOSAE_TESTS_ORCHESTRATOR_FAKES_H_
