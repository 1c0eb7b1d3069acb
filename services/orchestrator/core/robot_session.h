// The robot as the orchestrator drives it: its GraphNav map as a waypoint graph (with rooms from
// the waypoint names), navigation retried once, walking up to a point, pointing the hand camera at
// a map point, capturing — and the distance walked, from odometry read during each walk
// (odometer.h).
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_ROBOT_SESSION_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_ROBOT_SESSION_H_

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/geometry/se3.h"
#include "common/spot_client/robot.h"
#include "common/spot_client/robot_error.h"
#include "common/world/graph.h"
#include "losae/v1/perception.pb.h"
#include "losae/v1/types.pb.h"
#include "services/orchestrator/core/odometer.h"

namespace losae::orchestrator {

struct RobotSessionConfig {
  // Where the hand camera is held, in the body frame (x forward, z up from the body origin), and
  // the body origin's height above the map frame's ground (0 in the simulator): while exploring,
  geometry::Vec3 hand_in_body = {0.2, 0, 0.7};
  // and while looking at remembered objects during a search — high, about as high as Spot's arm
  // lifts the gripper, so that it looks down over a remembered object at what lies behind it
  // (measured in the simulator: at 0.7 m a present target was seen on the first visit of its stop
  // in 10 of 15 campus trials, at 1.3 m in 14 of 15; at 1.5 m the one hidden right behind a drill
  // on an orchard farm too).
  geometry::Vec3 scan_hand_in_body = {0.2, 0, 1.5};
  // Close up (after walking to an object) the hand is drawn back so the camera sees it whole.
  geometry::Vec3 close_hand_in_body = {0.0, 0, 0.8};
  double body_height_m = 0;
  // From the body origin to the front of the body (Spot is 1.1 m long): margins are kept from here.
  double body_half_length_m = 0.55;
  int navigation_attempts = 2;  // a failed navigation is retried once
  // How often odometry is read during a navigation for the distance walked (the navigation
  // feedback's waypoints fill in the corners between readings).
  absl::Duration odometry_period = absl::Milliseconds(250);
  // When the session ends (the orchestrator shuts down or takes the robot anew): return the lease,
  // and before that power off (stow, sit, cut motor power) if asked.
  bool return_lease_on_exit = true;
  bool power_off_on_exit = false;

  absl::Status Validate() const;
};

// How a walk along the map is going, for live updates.
struct WalkProgress {
  std::optional<spot::Pose2> pose;  // map frame; unset when GraphNav could not say
  double remaining_m = 0;
  std::vector<std::string> remaining_route;  // waypoints GraphNav has yet to reach, the goal last
};

// Who hears of a walk's progress, and how often at most (each report costs a status request).
struct WalkObserver {
  std::function<void(const WalkProgress&)> on_progress;
  absl::Duration period = absl::Milliseconds(200);
};

class RobotSession {
 public:
  // Connects, downloads the map and powers on.
  static absl::StatusOr<std::unique_ptr<RobotSession>> Start(std::unique_ptr<spot::Robot> robot,
                                                             const RobotSessionConfig& config);
  // Powers off and returns the lease, as configured.
  ~RobotSession();

  const world::WaypointGraph& graph() const { return *graph_; }
  // The map's waypoint nearest to (x, y) in the map frame.
  int NearestWaypoint(double x, double y) const;
  const v1::WaypointGraph& graph_proto() const { return graph_proto_; }
  // Room name → waypoints, from names like "w12 (tool storage)".
  const std::map<std::string, std::vector<std::string>>& rooms() const { return rooms_; }
  double distance_walked() const { return distance_walked_; }

  absl::StatusOr<spot::RobotStatus> Status();
  // The waypoint GraphNav localizes the robot at (the one it stands at, or the nearest).
  absl::StatusOr<std::string> CurrentWaypoint();
  // Where the robot is in the map frame (GraphNav's seed frame), z = 0.
  absl::StatusOr<geometry::Vec3> Position();

  // The robot's map pose as last read (by any motion, look or capture), without asking the robot.
  std::optional<spot::Pose2> LastPose() const { return last_pose_; }

  // NavigateTo with retries; the distance of every attempt is counted. The observer hears of the
  // walk at most once per its period.
  absl::Status NavigateTo(const std::string& waypoint_id, const WalkObserver& observer = {});
  // Walks straight to `standoff_m` short of `target` (map frame), facing it. Every motion and view
  // is planned in the map and sent in odometry's frame through one fresh localization: odometry
  // drifts and starts wherever the robot booted, the map does not.
  absl::Status WalkNear(const geometry::Vec3& target, double standoff_m);
  // Walks up to `target` until the front of the body is `margin_m` from it, facing it.
  absl::Status WalkUpTo(const geometry::Vec3& target, double margin_m) {
    return WalkNear(target, config_.body_half_length_m + margin_m);
  }
  double body_half_length_m() const { return config_.body_half_length_m; }
  // Turns the body in place to a map-frame heading.
  absl::Status TurnTo(double yaw);
  // Points the hand camera from where the robot stands at `target`, turned by `yaw_offset`; `close`
  // holds the hand back for an object within reach; `sideways_m` moves the hand this far to the
  // left of the line of sight to `target` (negative: right), at `hand_height_m` above the ground
  // (the scan's own height when unset), before it looks.
  absl::Status LookAt(const geometry::Vec3& target, double yaw_offset = 0, bool close = false,
                      double sideways_m = 0, std::optional<double> hand_height_m = std::nullopt);
  // Puts the hand camera at `camera` (map frame, within the arm's reach of where the robot
  // stands) and points it at `target`: a view taken again from the very place it was taken from.
  absl::Status LookFrom(const geometry::Vec3& camera, const geometry::Vec3& target);
  // Points the hand camera along body-relative yaw (radians, left positive) and pitch (down
  // positive).
  absl::Status LookAlong(double body_yaw, double pitch);
  // A capture as a perception request (raw RGB, depth, intrinsics, camera pose).
  absl::StatusOr<v1::DetectRequest> Capture();
  // Grasps, and on success takes the carry posture.
  absl::Status Grasp(double u, double v);
  // Puts the arm away: stowed, or carried in front while the gripper holds something.
  absl::Status Stow();
  // Puts down what the gripper holds: the hand low in front, the claw open (the object drops
  // there), the arm stowed.
  absl::Status PutDown();

  // What the session puts right by itself, each this many times in all from now (the orchestrator
  // allows one of each per episode), before the call that met it is made again:
  // - a lost lease: acquired again, the robot stood up if it lost power (a lease someone else
  //   holds is not taken);
  // - GraphNav lost the robot: it localizes again at the nearest fiducial in view;
  // - the robot no longer knows the session (it rebooted: tokens, lease and localization gone,
  //   motors off): log in, take the lease, localize, power on and stand.
  // What cannot be put right comes back with the original error and why the recovery failed.
  void AllowRecoveries(int times) {
    lease_retakes_left_ = relocalizations_left_ = logins_left_ = times;
    failed_recoveries_.clear();
  }

  spot::Robot& robot() { return *robot_; }

 private:
  RobotSession(std::unique_ptr<spot::Robot> robot, const RobotSessionConfig& config)
      : robot_(std::move(robot)), config_(config) {}
  absl::Status LoadMap();
  // The waypoints GraphNav walks through from `here` (map frame) to the goal, the goal last.
  std::vector<WalkOdometer::Corner> RouteAhead(const geometry::Vec3& here, int goal) const;
  // The waypoints of the map among `ids`, in order, with their positions.
  std::vector<WalkOdometer::Corner> Corners(const std::vector<std::string>& ids) const;
  absl::Status SetHand(const geometry::Vec3& hand, double yaw_in_body, double pitch);
  // The hand at `hand` (map frame) from a body standing at `body`, its camera turned to `target`
  // and then by `yaw_offset`.
  absl::Status PointHandFrom(const spot::Pose2& body, const geometry::Vec3& hand,
                             const geometry::Vec3& target, double yaw_offset);
  absl::Status Moving(const std::function<absl::Status()>& motion);
  // Puts right what `failure` says went wrong, if the session can and has recoveries left (OK:
  // make the call again), or says why not (the error to return); nullopt when nothing can be
  // done.
  std::optional<absl::Status> Recover(const absl::Status& failure);
  // `call` (returning absl::Status or StatusOr), made again after each fault Recover puts right.
  template <typename Call>
  auto Recovering(const Call& call) -> decltype(call());
  // After the lease or the login was taken again: motors on and standing, if they were cut.
  absl::Status StandIfPoweredOff();
  // As BD's fetch: the arm is stowed (or carrying) before the robot walks.
  absl::Status PrepareToWalk();
  // Stowed, or carried in front while the gripper holds something (a stow would be refused).
  absl::Status PutArmAway(const spot::RobotStatus& status);
  // A status of a localized robot (its map and odom poses of one instant); kNotLocalized when
  // GraphNav is lost.
  absl::StatusOr<spot::RobotStatus> Locate();
  absl::Status WalkToMapPose(const spot::RobotStatus& here, const spot::Pose2& goal_in_map);

  std::unique_ptr<spot::Robot> robot_;
  RobotSessionConfig config_;
  std::optional<world::WaypointGraph> graph_;
  v1::WaypointGraph graph_proto_;
  std::map<std::string, std::vector<std::string>> rooms_;
  double distance_walked_ = 0;
  std::optional<spot::Pose2> last_pose_;
  int lease_retakes_left_ = 0;
  int relocalizations_left_ = 0;
  int logins_left_ = 0;
  // Since AllowRecoveries: the recoveries that failed, by fault, with why.
  std::map<spot::RobotError, absl::Status> failed_recoveries_;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_ROBOT_SESSION_H_
