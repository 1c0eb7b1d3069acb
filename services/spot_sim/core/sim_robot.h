// The simulated Spot: a robot on a world file's waypoint graph with power, stance, lease and auth
// state, GraphNav-style navigation along geodesic routes at a walking speed (scaled in time: 0 is
// instant), SE2 walks off the graph, an arm that points the hand camera, grasping at a pixel, an
// odometer, and fault injection. Pure: the gRPC services in services/spot_sim/service only convert.
#ifndef LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ROBOT_H_
#define LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ROBOT_H_

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/world/world.h"
#include "services/spot_sim/core/sim_access.h"
#include "services/spot_sim/core/sim_estop.h"
#include "services/spot_sim/render/renderer.h"

namespace losae::sim {

struct SimConfig {
  // What RobotIdService reports (robot k of a fleet: LOSAE-SIM-000<k+1>).
  std::string serial_number = "LOSAE-SIM-0001";
  double walk_speed_mps = 1.0;
  // Seconds of simulated motion per second of wall time are 1 / time_scale; 0 = instant.
  double time_scale = 0.0;
  // A hand camera capture's share of the simulated clock (GroundTruth.clock_seconds): aiming the
  // arm and taking the image, about 2 s on a Spot.
  double look_seconds = 2.0;
  // A turn in place (a walk to the pose it stands at, another heading) takes the simulated clock
  // |Δyaw| / turn_rate_rad_s: a half turn about 3 s (an assumption, not a measured Spot figure).
  // Headings changed while walking cost nothing more than the walk.
  double turn_rate_rad_s = 1.0;
  // With time_scale > 0, a capture also takes look_seconds × time_scale of wall time, so that the
  // robots of a fleet keep pace with each other looks included (off: captures are immediate, as
  // before the clock, and only walks take wall time).
  bool pace_looks = false;
  uint64_t seed = 1;
  std::string username = "user";
  std::string password = "password";
  absl::Duration token_lifetime = absl::Hours(12);
  // A lease not retained for this long goes stale and is revoked.
  absl::Duration lease_timeout = absl::Seconds(10);
  double grasp_success_rate = 1.0;
  // Objects farther than this from the body cannot be grasped.
  double grasp_reach_m = 1.2;
  // Tool-sized, so the 175 mm gripper can close across it.
  double object_size_m = 0.15;
  PinholeCamera camera;
  // Odometry as a real robot's: it drifts as the robot walks (a fraction of the distance, and a
  // heading error per metre), and its frame starts wherever the robot boots — at a random pose in
  // the map unless `random_odometry_origin` is false.
  double odometry_drift = 0.01;
  double odometry_yaw_drift_deg_per_m = 0.2;
  bool random_odometry_origin = true;
  // The "vision" frame (odometry fused with what the cameras see) drifts too, this fraction of
  // odometry's, from an origin of its own.
  double vision_drift_fraction = 0.25;
  // GraphNav localizes at a fiducial this close: an object's ArUco marker, or the dock at the
  // waypoint the robot boots at.
  double fiducial_range_m = 6.0;
  // The robot's clock against the host's (robot = host + skew): a client must estimate it by time
  // sync and correct every end time it sends.
  absl::Duration clock_skew = absl::ZeroDuration();
  // The camera is read wrong now and then, as a real detector is: per frame, the chance that one
  // object in view shows the marker of another label (a false detection; with none in view, a
  // stray one on the ground ahead), and per frame and object of a look-alike pair (the world's
  // `lookalikes`) the chance it shows its partner's (at 3 m and farther; in proportion down to
  // none within 1 m: up close a detector tells them apart); and pixel noise (standard deviation in grey
  // levels), which makes the detector's confidence waver.
  struct Misreading {
    double false_detection_rate = 0;
    double lookalike_rate = 0.3;
    double image_noise = 0;
    absl::Status Validate() const;
  } misreading;
  // As a robot out of the box: motor power needs a registered, checked-in estop endpoint.
  bool estop_required = true;

  absl::Status Validate() const;
};

struct SimFaults {
  double navigation_failure_rate = 0;
  double image_error_rate = 0;
  int added_latency_ms = 0;
  // The operator's estop (a button on their own endpoint): the robot cuts power at once.
  bool estop = false;
};

struct SimObject {
  std::string label;
  std::string waypoint_id;
  Point3d position;  // bottom centre, map frame
  int marker_id = -1;
};

struct BodyPose {
  double x = 0;
  double y = 0;
  double yaw = 0;
};

enum class MotionStatus { kInProgress, kReached, kFailed };

// Why a motion failed or was refused, typed here once; the service maps each to the Spot API's
// status enums in one place (sim_services.cc, "Spot API statuses").
enum class MotionFailure {
  kNone,
  kStuck,
  kUnknownCommand,
  kTimedOut,
  kOverridden,
  kEstopped,
  kPoweredOff,
  kNoPath,
};
// "stuck", "unknown command", ...: for messages and logs.
const char* MotionFailureText(MotionFailure failure);
// The failure an error of NavigateTo carries (kNone for any other error).
MotionFailure MotionFailureOf(const absl::Status& status);

// Finished motions and grasps kept for their feedback: the newest this many (a client asks about
// a command for seconds, not for the robot's whole life).
inline constexpr size_t kKeptCommands = 256;
// Drops the oldest (lowest id) of a map of commands by id beyond kKeptCommands.
template <typename ById>
void KeepNewestCommands(ById& by_id) {
  while (by_id.size() > kKeptCommands) by_id.erase(by_id.begin());
}

struct MotionFeedback {
  MotionStatus status = MotionStatus::kInProgress;
  double remaining_m = 0;
  MotionFailure failure = MotionFailure::kNone;
  // A pick's own reason ("no object at that pixel", "the grasp slipped").
  std::string grasp_failure;
  std::vector<std::string> remaining_route;
};

struct Capture {
  RenderedView view;
  PinholeCamera camera;
  CameraPose camera_pose;  // map frame
  absl::Time time;
};

struct GroundTruth {
  BodyPose body;
  std::string waypoint_id;  // the waypoint the robot is at or nearest to
  double odometer_m = 0;
  // The simulated seconds the robot has spent since the last Reset: walking (the odometer at
  // walk_speed_mps), turning in place (turn_rate_rad_s) and capturing (look_seconds each); its
  // clock, whatever the time_scale.
  double clock_seconds = 0;
  std::string held_object;
  double gripper_open = 0;  // 0 closed .. 1 fully open
  std::vector<SimObject> objects;
  bool motors_on = false;
  bool standing = false;
  bool arm_stowed = true;
  // The hand in the body frame, and where it looks (yaw from the body's heading, pitch down).
  Point3d hand_in_body;
  double hand_yaw = 0;
  double hand_pitch = 0;
};

class SimRobot;

// What the robots of one simulated farm share: the objects on it (placed once, there for all; one
// robot's grasp takes the object away from the others' view), and the mutex every one of them
// holds while it reads or changes anything, its own state included (one lock order, no deadlock).
struct SimScene {
  std::mutex mu;
  std::vector<SimObject> objects;
  std::vector<SimRobot*> robots;
};

class SimRobot {
 public:
  // Boots at `start` (default: the world's first waypoint), where its dock fiducial is.
  static absl::StatusOr<std::unique_ptr<SimRobot>> Create(world::World world, SimConfig config,
                                                          const std::string& start = "");
  // `starts.size()` robots on one farm (SimScene): robot k boots at starts[k] (empty: the world's
  // first waypoint) with the seed config.seed + k (its own faults, odometry and grasps), its own
  // login, lease and estop.
  static absl::StatusOr<std::vector<std::unique_ptr<SimRobot>>> CreateFleet(
      world::World world, SimConfig config, const std::vector<std::string>& starts);
  ~SimRobot();

  // Reloads a world (or the current one) and puts the robot at `start` (default: first waypoint).
  // The farm's objects are staged anew for every robot on it; a new world is every robot's (the
  // others stay where they are when their waypoint is in it, else go to its first).
  absl::Status Reset(std::optional<world::World> world, uint64_t seed, const std::string& start);
  absl::Status PlaceObject(SimObject object);
  // How many were removed (the one held too); INVALID_ARGUMENT for an empty label.
  absl::StatusOr<int> RemoveObject(const std::string& label);
  void SetFaults(const SimFaults& faults, std::optional<double> grasp_success_rate);
  // INVALID_ARGUMENT naming a rate outside [0, 1] or a noise outside [0, 64].
  absl::Status SetMisreading(const SimConfig::Misreading& misreading);
  SimConfig::Misreading misreading() const;
  std::string serial_number() const { return config_.serial_number; }
  // SimConfig::time_scale from now on; a motion under way goes on from where it is.
  // INVALID_ARGUMENT unless finite and >= 0.
  absl::Status SetTimeScale(double time_scale, bool pace_looks = false);
  SimFaults faults() const;
  GroundTruth Truth();
  // A copy: Reset replaces the world under callers that would hold a reference.
  world::World world() const {
    std::lock_guard<std::mutex> lock(mu_);
    return world_;
  }
  absl::Duration clock_skew() const { return config_.clock_skew; }
  // The hand camera's model (its resolution and intrinsics).
  const PinholeCamera& hand_camera() const { return config_.camera; }

  // Tokens and the body lease: the robot's auth and lease services.
  SimAccess& access() { return *access_; }
  // The software estop's check-ins and status (a configuration change goes through the robot,
  // which refuses it while the motors are on).
  SimEstop& estop() { return *estop_; }
  EstopSetResult SetEstopConfig(const std::string& target_config_id,
                                std::vector<EstopEndpointSpec> endpoints, EstopConfigSpec* active);
  EstopDeregisterResult DeregisterEstop(const std::string& target_config_id,
                                        const EstopEndpointSpec& target);
  // The estop as the robot reports it: the software estop's status, with the operator's on top.
  EstopStatus EstopState();

  // Power and stance. FAILED_PRECONDITION when estopped (saying why) or not powered.
  absl::Status PowerOn();
  absl::Status PowerOff();
  absl::Status Stand();

  // Navigation along the geodesic route to a waypoint; returns a command id. A motion stops where
  // it is at its end time (on the robot's clock, polled or not) unless renewed before.
  absl::StatusOr<uint32_t> NavigateTo(const std::string& waypoint_id,
                                      absl::Time end_time = absl::InfiniteFuture());
  MotionFeedback NavigationFeedback(uint32_t command_id);
  // A new end time for the motion under way; NOT_FOUND for an id that is not (unknown, finished,
  // expired or overridden), as the robot refuses to renew it.
  absl::Status RenewMotion(uint32_t command_id, absl::Time end_time);
  // Walk in a straight line to a pose in the map frame (the services convert from odom).
  absl::StatusOr<uint32_t> WalkTo(BodyPose goal, absl::Time end_time = absl::InfiniteFuture());
  MotionFeedback WalkFeedback(uint32_t command_id);

  // The hand (camera) pose relative to the body: position in the body frame, and where the camera
  // looks (yaw relative to the body heading, pitch down).
  absl::Status SetHandPose(Point3d hand_in_body, double yaw, double pitch);
  // Keeps the hand where it is and turns the camera to look at a map point.
  absl::Status PointCameraAt(Point3d target);
  // Stow refuses (FAILED_PRECONDITION) while the gripper holds something: the robot would drop it
  // on its back. Carry holds the hand low in front, with or without an item.
  absl::Status Stow();
  absl::Status Ready();
  absl::Status Carry();
  // The claw: 0 closed .. 1 fully open. Opening it while it holds something lets go: the object
  // falls to the ground below the hand (and is an object of the farm again, marker and all).
  absl::Status SetGripper(double open_fraction);

  absl::StatusOr<Capture> CaptureHand();
  // Grasps what the pixel of `capture` shows: the nearest object within reach on that ray.
  absl::StatusOr<uint32_t> PickAtPixel(const Capture& capture, double u, double v);
  // kReached (holding it) or kFailed with the reason.
  MotionFeedback PickFeedback(uint32_t command_id);

  BodyPose body();
  CameraPose camera_pose();
  std::string current_waypoint();

  // The body as odometry has it, in the odom frame; and odom → map, which drifts.
  BodyPose odom_body();
  BodyPose MapFromOdom(const BodyPose& in_odom);
  // The body in the vision frame; and a pose in odom (or vision) into the map.
  BodyPose vision_body();
  BodyPose MapFromFrame(bool vision, const BodyPose& in_frame);
  BodyPose OdomFromMap(const BodyPose& in_map);
  // GraphNav's localization: lost at boot; found at a fiducial in range, or from a waypoint guess
  // within `max_distance_m` of the truth. FAILED_PRECONDITION saying why otherwise.
  bool localized();
  absl::Status LocalizeAtFiducial();
  absl::Status LocalizeNear(const std::string& waypoint_id, double max_distance_m);
  // A reboot where the robot stands: a new odom origin, localization lost, motors off, lease and
  // tokens gone.
  void Reboot();
  // GraphNav loses the robot where it stands; odometry and everything else go on.
  void LoseLocalization();

 private:
  struct Motion {
    uint32_t id = 0;
    std::vector<Point3d> path;           // polyline in the map, z unused
    std::vector<std::string> waypoints;  // for navigation: the route's waypoints
    std::vector<double> waypoint_at;     // and how far along the path each lies
    double length = 0;
    double start_odometer = 0;
    double odometry_travelled = 0;  // how much of the path odometry has integrated
    absl::Time started;
    double fail_at = -1;  // fraction of the path where it gets stuck, < 0 = never
    double final_yaw = 0;
    absl::Time end_time = absl::InfiniteFuture();
    bool navigation = true;
    MotionStatus status = MotionStatus::kInProgress;
    MotionFailure failure = MotionFailure::kNone;
  };
  struct Grasp {
    MotionStatus status = MotionStatus::kFailed;
    std::string failure;
  };

  explicit SimRobot(std::shared_ptr<SimScene> scene)
      : scene_(std::move(scene)), mu_(scene_->mu), objects_(scene_->objects) {}
  static absl::StatusOr<std::unique_ptr<SimRobot>> CreateIn(std::shared_ptr<SimScene> scene,
                                                             world::World world, SimConfig config,
                                                             const std::string& start);
  // A world every robot of the scene has: this robot's (validated) world and graph.
  void TakeWorldLocked(const world::World& world, const world::WaypointGraph& graph);
  // Brings the robot to `now`: the motion under way advances (to its end time, or to the moment
  // an estop stopped it), and an estop cuts the motors.
  void AdvanceLocked(absl::Time now);
  void AdvanceMotionLocked(absl::Time until);
  // When the estop (software or the operator's) stopped the robot, if it is stopped now.
  std::optional<absl::Time> StoppedSinceLocked(absl::Time now) const;
  // FAILED_PRECONDITION "estopped: <why>" while stopped.
  absl::Status NotEstoppedLocked(absl::Time now) const;
  // Moves the body and integrates the move into odometry, with its drift.
  void MoveBodyLocked(const BodyPose& next);
  void BootOdometryLocked(uint64_t seed);
  void StartMotionLocked(Motion motion);
  MotionFeedback FeedbackLocked(uint32_t id, bool navigation);
  std::vector<SceneBox> SceneLocked() const;
  // The scene as this frame's camera reads it: some markers swapped (SimConfig::Misreading).
  std::vector<SceneBox> MisreadLocked(std::vector<SceneBox> boxes, const CameraPose& camera);
  // Marker id → label of the world (and its inverse, and each label's look-alikes).
  void IndexMarkersLocked();
  CameraPose CameraPoseLocked() const;
  std::string NearestWaypointLocked() const;
  std::string NearestWaypointLocked(double x, double y) const;
  bool Bernoulli(double p);

  std::shared_ptr<SimScene> scene_;
  std::mutex& mu_;  // the scene's
  world::World world_;
  std::unique_ptr<world::WaypointGraph> graph_;
  SimConfig config_;
  SimFaults faults_;
  std::mt19937_64 rng_;
  std::vector<SimObject>& objects_;  // the scene's
  std::map<std::string, int> marker_of_label_;
  std::vector<std::string> marked_labels_;
  std::map<std::string, std::vector<std::string>> lookalikes_of_;
  BodyPose body_;
  BodyPose odom_body_;
  BodyPose vision_body_;
  bool localized_ = false;
  uint64_t boots_ = 0;
  std::string dock_waypoint_;
  std::string waypoint_;  // empty while off the graph
  double odometer_ = 0;
  int captures_ = 0;  // since the last Reset
  double turned_in_place_rad_ = 0;  // since the last Reset
  bool motors_on_ = false;
  bool standing_ = false;
  Point3d hand_in_body_ = {0.55, 0, 0.55};
  double hand_yaw_ = 0;
  double hand_pitch_ = 0.35;
  bool arm_stowed_ = true;
  std::string held_object_;
  int held_marker_ = -1;
  double gripper_open_ = 0;
  std::unique_ptr<SimAccess> access_;
  std::unique_ptr<SimEstop> estop_;
  // When the operator's estop was pressed (faults_.estop).
  absl::Time operator_estop_since_;
  uint32_t next_command_ = 1;
  std::optional<Motion> motion_;
  std::map<uint32_t, Motion> finished_motions_;
  std::map<uint32_t, Grasp> grasps_;
};

}  // namespace losae::sim

#endif  // LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ROBOT_H_
