#include "services/spot_sim/core/sim_robot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"

namespace losae::sim {
namespace {

constexpr double kMaxObjectDistanceM = 100;
constexpr char kMotionFailurePayload[] = "type.losae.dev/sim.MotionFailure";

double Hypot(const Point3d& a, const Point3d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// a ∘ b of planar poses (b given in a's frame), and the inverse.
BodyPose Compose(const BodyPose& a, const BodyPose& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y,
          std::remainder(a.yaw + b.yaw, 2 * M_PI)};
}

BodyPose Inverse(const BodyPose& a) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, -a.yaw};
}

std::vector<SimObject> ObjectsOf(const world::World& world) {
  std::vector<SimObject> objects;
  for (const world::Object& o : world.objects) {
    objects.push_back({o.label, o.waypoint, {o.x, o.y, o.z}, o.marker_id.value_or(-1)});
  }
  return objects;
}

}  // namespace

const char* MotionFailureText(MotionFailure failure) {
  switch (failure) {
    case MotionFailure::kNone:
      return "";
    case MotionFailure::kStuck:
      return "stuck";
    case MotionFailure::kUnknownCommand:
      return "unknown command";
    case MotionFailure::kTimedOut:
      return "command timed out";
    case MotionFailure::kOverridden:
      return "overridden by a newer command";
    case MotionFailure::kEstopped:
      return "estopped";
    case MotionFailure::kPoweredOff:
      return "powered off";
    case MotionFailure::kNoPath:
      return "no path";
  }
  return "";
}

MotionFailure MotionFailureOf(const absl::Status& status) {
  const auto payload = status.GetPayload(kMotionFailurePayload);
  if (!payload.has_value()) return MotionFailure::kNone;
  for (MotionFailure f : {MotionFailure::kStuck, MotionFailure::kUnknownCommand,
                          MotionFailure::kTimedOut, MotionFailure::kOverridden,
                          MotionFailure::kEstopped, MotionFailure::kPoweredOff,
                          MotionFailure::kNoPath}) {
    if (*payload == MotionFailureText(f)) return f;
  }
  return MotionFailure::kNone;
}

absl::Status SimConfig::Validate() const {
  if (!(walk_speed_mps > 0)) return absl::InvalidArgumentError("walk speed must be positive");
  if (!(look_seconds >= 0) || !std::isfinite(look_seconds))
    return absl::InvalidArgumentError("look_seconds must be >= 0");
  if (!(turn_rate_rad_s > 0) || !std::isfinite(turn_rate_rad_s))
    return absl::InvalidArgumentError("turn_rate_rad_s must be positive");
  if (!(time_scale >= 0) || !std::isfinite(time_scale)) {
    return absl::InvalidArgumentError("time_scale must be >= 0 (0 = instant, 1 = real time)");
  }
  if (grasp_success_rate < 0 || grasp_success_rate > 1) {
    return absl::InvalidArgumentError("grasp_success_rate must be within [0, 1]");
  }
  if (username.empty()) return absl::InvalidArgumentError("username must not be empty");
  if (odometry_drift < 0 || odometry_drift > 0.5 || std::abs(odometry_yaw_drift_deg_per_m) > 45) {
    return absl::InvalidArgumentError(
        "odometry_drift must be within [0, 0.5] and odometry_yaw_drift_deg_per_m within ±45");
  }
  if (fiducial_range_m < 0) return absl::InvalidArgumentError("fiducial_range_m must be >= 0");
  if (absl::Status s = misreading.Validate(); !s.ok()) return s;
  if (!(vision_drift_fraction >= 0 && vision_drift_fraction <= 1))
    return absl::InvalidArgumentError("vision_drift_fraction must be within [0, 1]");
  return absl::OkStatus();
}

absl::Status SimConfig::Misreading::Validate() const {
  for (double rate : {false_detection_rate, lookalike_rate}) {
    if (!(rate >= 0 && rate <= 1))
      return absl::InvalidArgumentError(
          "false_detection_rate and lookalike_rate must be within [0, 1]");
  }
  if (!(image_noise >= 0 && image_noise <= 64))
    return absl::InvalidArgumentError("image_noise must be within [0, 64] grey levels");
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<SimRobot>> SimRobot::Create(world::World world, SimConfig config,
                                                           const std::string& start) {
  return CreateIn(std::make_shared<SimScene>(), std::move(world), std::move(config), start);
}

absl::StatusOr<std::vector<std::unique_ptr<SimRobot>>> SimRobot::CreateFleet(
    world::World world, SimConfig config, const std::vector<std::string>& starts) {
  if (starts.empty()) return absl::InvalidArgumentError("a fleet needs at least one robot");
  auto scene = std::make_shared<SimScene>();
  std::vector<std::unique_ptr<SimRobot>> robots;
  for (size_t k = 0; k < starts.size(); ++k) {
    SimConfig own = config;
    own.seed = config.seed + k;
    own.serial_number = absl::StrFormat("LOSAE-SIM-%04d", k + 1);
    // The first robot stages the farm's objects; the others boot on it as it is.
    absl::StatusOr<std::unique_ptr<SimRobot>> robot = CreateIn(scene, world, own, starts[k]);
    if (!robot.ok()) {
      return absl::Status(robot.status().code(),
                          absl::StrCat("robot ", k, ": ", robot.status().message()));
    }
    robots.push_back(*std::move(robot));
  }
  return robots;
}

SimRobot::~SimRobot() {
  std::lock_guard<std::mutex> lock(mu_);
  scene_->robots.erase(std::remove(scene_->robots.begin(), scene_->robots.end(), this),
                       scene_->robots.end());
}

absl::StatusOr<std::unique_ptr<SimRobot>> SimRobot::CreateIn(std::shared_ptr<SimScene> scene,
                                                             world::World world, SimConfig config,
                                                             const std::string& start) {
  if (absl::Status status = config.Validate(); !status.ok()) return status;
  std::unique_ptr<SimRobot> robot(new SimRobot(std::move(scene)));
  robot->config_ = std::move(config);
  robot->access_ = std::make_unique<SimAccess>(SimAccessConfig{
      robot->config_.username, robot->config_.password, robot->config_.token_lifetime,
      robot->config_.lease_timeout, robot->config_.seed});
  robot->estop_ = std::make_unique<SimEstop>(robot->config_.estop_required, robot->config_.seed);
  absl::Status status = robot->Reset(std::move(world), robot->config_.seed, start);
  if (!status.ok()) return status;
  std::lock_guard<std::mutex> lock(robot->mu_);
  robot->scene_->robots.push_back(robot.get());
  return robot;
}

void SimRobot::TakeWorldLocked(const world::World& world, const world::WaypointGraph& graph) {
  world_ = world;
  graph_ = std::make_unique<world::WaypointGraph>(graph);
  IndexMarkersLocked();
  held_object_.clear();
  held_marker_ = -1;
  grasps_.clear();
  if (!graph_->IndexOf(waypoint_).has_value()) {
    body_ = {graph_->x(0), graph_->y(0), 0};
    waypoint_ = world_.waypoints.front().id;
    motion_.reset();
  }
}

absl::Status SimRobot::Reset(std::optional<world::World> world, uint64_t seed,
                             const std::string& start) {
  std::lock_guard<std::mutex> lock(mu_);
  if (world.has_value()) {
    if (absl::Status status = world::ValidateWorld(*world); !status.ok()) return status;
    absl::StatusOr<world::WaypointGraph> graph = world::BuildGraph(*world);
    if (!graph.ok()) return graph.status();
    world_ = *std::move(world);
    graph_ = std::make_unique<world::WaypointGraph>(*std::move(graph));
    IndexMarkersLocked();
    for (SimRobot* other : scene_->robots) {
      if (other != this) other->TakeWorldLocked(world_, *graph_);
    }
  }
  const std::string at = start.empty() ? world_.waypoints.front().id : start;
  std::optional<int> node = graph_->IndexOf(at);
  if (!node.has_value()) {
    return absl::InvalidArgumentError(absl::StrCat("unknown start waypoint \"", at, "\""));
  }
  rng_.seed(seed);
  objects_ = ObjectsOf(world_);
  // What the others held is back on the farm as staged.
  for (SimRobot* other : scene_->robots) {
    if (other == this) continue;
    other->held_object_.clear();
    other->held_marker_ = -1;
  }
  // Staging a trial carries the robot to its start while GraphNav keeps track: odometry's frame
  // stays where it was and the robot stays localized. A new world is a new boot there.
  const BodyPose map_T_odom = Compose(body_, Inverse(odom_body_));
  const BodyPose map_T_vision = Compose(body_, Inverse(vision_body_));
  body_ = {graph_->x(*node), graph_->y(*node), 0};
  odom_body_ = Compose(Inverse(map_T_odom), body_);
  vision_body_ = Compose(Inverse(map_T_vision), body_);
  if (world.has_value()) {
    dock_waypoint_ = at;
    BootOdometryLocked(seed);
  }
  waypoint_ = at;
  odometer_ = 0;
  captures_ = 0;
  turned_in_place_rad_ = 0;
  motors_on_ = standing_ = false;
  held_object_.clear();
  held_marker_ = -1;
  gripper_open_ = 0;
  arm_stowed_ = true;
  motion_.reset();
  finished_motions_.clear();
  grasps_.clear();
  if (access_ != nullptr) access_->RevokeLease();
  faults_ = SimFaults{};
  hand_in_body_ = {0.55, 0, 0.55};
  hand_yaw_ = 0;
  hand_pitch_ = 0.35;
  return absl::OkStatus();
}

void SimRobot::BootOdometryLocked(uint64_t seed) {
  localized_ = false;
  if (!config_.random_odometry_origin) {
    odom_body_ = vision_body_ = body_;
    return;
  }
  // Odometry starts at the body, in a frame anywhere in (and turned anyhow against) the map; so
  // does vision's, in a frame of its own.
  std::mt19937_64 rng(seed ^ 0x6f646f6dULL ^ static_cast<uint64_t>(++boots_));
  std::uniform_real_distribution<double> offset(-50, 50), angle(-M_PI, M_PI);
  const BodyPose map_T_odom = {offset(rng), offset(rng), angle(rng)};
  odom_body_ = Compose(Inverse(map_T_odom), body_);
  const BodyPose map_T_vision = {offset(rng), offset(rng), angle(rng)};
  vision_body_ = Compose(Inverse(map_T_vision), body_);
}

void SimRobot::MoveBodyLocked(const BodyPose& next) {
  // The true step, in the body frame before it; odometry sees it scaled and turned a little.
  const BodyPose step = Compose(Inverse(body_), next);
  const double length = std::hypot(step.x, step.y);
  const double scale = 1 + config_.odometry_drift;
  const BodyPose seen = {step.x * scale, step.y * scale,
                         step.yaw + length * config_.odometry_yaw_drift_deg_per_m * M_PI / 180};
  odom_body_ = Compose(odom_body_, seen);
  // Vision fuses the legs with what the cameras see: the same kind of error, smaller.
  const double v = config_.vision_drift_fraction;
  const BodyPose seen_by_vision = {
      step.x * (1 + v * config_.odometry_drift), step.y * (1 + v * config_.odometry_drift),
      step.yaw + v * length * config_.odometry_yaw_drift_deg_per_m * M_PI / 180};
  vision_body_ = Compose(vision_body_, seen_by_vision);
  body_ = next;
}

absl::Status SimRobot::PlaceObject(SimObject object) {
  std::lock_guard<std::mutex> lock(mu_);
  if (object.label.empty()) return absl::InvalidArgumentError("label must not be empty");
  if (!object.waypoint_id.empty() && !graph_->IndexOf(object.waypoint_id).has_value()) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown waypoint \"", object.waypoint_id, "\""));
  }
  if (!std::isfinite(object.position.x) || !std::isfinite(object.position.y) ||
      !std::isfinite(object.position.z)) {
    return absl::InvalidArgumentError("position must be finite");
  }
  if (object.marker_id < -1 || object.marker_id > world::kMaxMarkerId) {
    return absl::InvalidArgumentError("marker_id must be within 0..249 (or -1 for none)");
  }
  // As in a world file: a marker names one label (perception reads the label from it).
  for (const SimObject& other : objects_) {
    if (object.marker_id >= 0 && other.marker_id == object.marker_id &&
        other.label != object.label) {
      return absl::InvalidArgumentError(
          absl::StrCat("marker_id ", object.marker_id, " already names \"", other.label, "\""));
    }
  }
  // On the farm: within reach of the map (the camera renders nothing farther anyway).
  double nearest = std::numeric_limits<double>::infinity();
  for (int node = 0; node < graph_->size(); ++node) {
    nearest = std::min(nearest, std::hypot(graph_->x(node) - object.position.x,
                                           graph_->y(node) - object.position.y));
  }
  if (nearest > kMaxObjectDistanceM || std::abs(object.position.z) > kMaxObjectDistanceM) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "position (%.6g, %.6g, %.6g) is %.6g m from the nearest waypoint (at most %.0f m)",
        object.position.x, object.position.y, object.position.z, nearest, kMaxObjectDistanceM));
  }
  objects_.push_back(std::move(object));
  return absl::OkStatus();
}

absl::StatusOr<int> SimRobot::RemoveObject(const std::string& label) {
  if (label.empty()) return absl::InvalidArgumentError("label must not be empty");
  std::lock_guard<std::mutex> lock(mu_);
  const size_t before = objects_.size();
  objects_.erase(std::remove_if(objects_.begin(), objects_.end(),
                                [&](const SimObject& o) { return o.label == label; }),
                 objects_.end());
  int removed = static_cast<int>(before - objects_.size());
  if (held_object_ == label) {
    held_object_.clear();
    ++removed;
  }
  return removed;
}

void SimRobot::SetFaults(const SimFaults& faults, std::optional<double> grasp_success_rate) {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  if (faults.estop && !faults_.estop) operator_estop_since_ = now;
  faults_ = faults;
  if (grasp_success_rate.has_value()) config_.grasp_success_rate = *grasp_success_rate;
  AdvanceLocked(now);
}

std::optional<absl::Time> SimRobot::StoppedSinceLocked(absl::Time now) const {
  std::optional<absl::Time> since = estop_->StoppedSince(now);
  if (faults_.estop && (!since.has_value() || operator_estop_since_ < *since))
    since = operator_estop_since_;
  return since;
}

absl::Status SimRobot::NotEstoppedLocked(absl::Time now) const {
  if (faults_.estop) return absl::FailedPreconditionError("estopped: the operator's estop is pressed");
  if (!StoppedSinceLocked(now).has_value()) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrCat("estopped: ", estop_->Status(now).details));
}

EstopSetResult SimRobot::SetEstopConfig(const std::string& target_config_id,
                                        std::vector<EstopEndpointSpec> endpoints,
                                        EstopConfigSpec* active) {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  const EstopSetResult result =
      estop_->SetConfig(target_config_id, std::move(endpoints), motors_on_, now, active);
  AdvanceLocked(now);
  return result;
}

EstopDeregisterResult SimRobot::DeregisterEstop(const std::string& target_config_id,
                                                const EstopEndpointSpec& target) {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  return estop_->Deregister(target_config_id, target, motors_on_);
}

EstopStatus SimRobot::EstopState() {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  EstopStatus status = estop_->Status(now);
  if (faults_.estop) {
    status.level = EstopLevel::kCut;
    status.details = "the operator's estop is pressed";
  }
  return status;
}

SimFaults SimRobot::faults() const {
  std::lock_guard<std::mutex> lock(mu_);
  return faults_;
}

GroundTruth SimRobot::Truth() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  GroundTruth truth;
  truth.body = body_;
  truth.waypoint_id = waypoint_.empty() ? NearestWaypointLocked() : waypoint_;
  truth.odometer_m = odometer_;
  truth.clock_seconds = odometer_ / config_.walk_speed_mps + captures_ * config_.look_seconds +
                        turned_in_place_rad_ / config_.turn_rate_rad_s;
  truth.held_object = held_object_;
  truth.gripper_open = gripper_open_;
  truth.objects = objects_;
  if (!held_object_.empty()) {
    // What the gripper holds travels with the robot, in front of the body at hand height.
    truth.objects.push_back(
        {held_object_,
         truth.waypoint_id,
         {body_.x + 0.6 * std::cos(body_.yaw), body_.y + 0.6 * std::sin(body_.yaw), 0.5},
         -1});
  }
  truth.motors_on = motors_on_;
  truth.standing = standing_;
  truth.arm_stowed = arm_stowed_;
  truth.hand_in_body = hand_in_body_;
  truth.hand_yaw = hand_yaw_;
  truth.hand_pitch = hand_pitch_;
  return truth;
}

absl::Status SimRobot::PowerOn() {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  if (absl::Status estopped = NotEstoppedLocked(now); !estopped.ok()) return estopped;
  motors_on_ = true;
  return absl::OkStatus();
}

absl::Status SimRobot::PowerOff() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  if (motion_.has_value() && motion_->status == MotionStatus::kInProgress) {
    motion_->status = MotionStatus::kFailed;
    motion_->failure = MotionFailure::kPoweredOff;
  }
  motors_on_ = standing_ = false;
  return absl::OkStatus();
}

absl::Status SimRobot::Stand() {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  if (absl::Status estopped = NotEstoppedLocked(now); !estopped.ok()) return estopped;
  if (!motors_on_) return absl::FailedPreconditionError("motors are off: power on first");
  standing_ = true;
  return absl::OkStatus();
}

bool SimRobot::Bernoulli(double p) {
  return p > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < p;
}

void SimRobot::StartMotionLocked(Motion motion) {
  AdvanceLocked(absl::Now());
  if (motion_.has_value()) {
    if (motion_->status == MotionStatus::kInProgress) {
      motion_->status = MotionStatus::kFailed;
      motion_->failure = MotionFailure::kOverridden;
    }
    finished_motions_[motion_->id] = *motion_;
    KeepNewestCommands(finished_motions_);
  }
  motion_ = std::move(motion);
  AdvanceLocked(absl::Now());
}

absl::StatusOr<uint32_t> SimRobot::NavigateTo(const std::string& waypoint_id,
                                              absl::Time end_time) {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  if (absl::Status estopped = NotEstoppedLocked(now); !estopped.ok()) return estopped;
  if (!localized_) return absl::FailedPreconditionError("not localized to the map");
  if (!motors_on_ || !standing_) {
    return absl::FailedPreconditionError("the robot must be powered on and standing");
  }
  std::optional<int> goal = graph_->IndexOf(waypoint_id);
  if (!goal.has_value()) {
    return absl::NotFoundError(absl::StrCat("unknown waypoint \"", waypoint_id, "\""));
  }
  Motion motion;
  motion.id = next_command_++;
  motion.navigation = true;
  motion.start_odometer = odometer_;
  motion.started = now;
  motion.end_time = end_time;
  // Off the graph, the robot first walks back to its nearest waypoint.
  const std::string from = waypoint_.empty() ? NearestWaypointLocked() : waypoint_;
  const int from_node = *graph_->IndexOf(from);
  const Point3d here = {body_.x, body_.y, 0};
  motion.path.push_back(here);
  std::vector<double> cumulative = {0};
  if (waypoint_.empty()) {
    motion.path.push_back({graph_->x(from_node), graph_->y(from_node), 0});
    cumulative.push_back(Hypot(here, motion.path.back()));
  }
  world::ShortestPaths paths = graph_->From(from_node);
  if (!paths.Reachable(*goal)) {
    absl::Status no_path = absl::FailedPreconditionError(
        absl::StrCat("no path from \"", from, "\" to \"", waypoint_id, "\""));
    no_path.SetPayload(kMotionFailurePayload,
                       absl::Cord(MotionFailureText(MotionFailure::kNoPath)));
    return no_path;
  }
  const std::vector<int> route = paths.RouteTo(*goal);
  motion.waypoints = graph_->RouteIds(route);
  for (int node : route) {
    motion.waypoint_at.push_back(cumulative.back() + paths.distance[static_cast<size_t>(node)]);
  }
  for (size_t i = 1; i < route.size(); ++i) {
    motion.path.push_back({graph_->x(route[i]), graph_->y(route[i]), 0});
    // The edge's own length (which may exceed the straight line), as the odometer counts it.
    cumulative.push_back(cumulative.back() + (paths.distance[static_cast<size_t>(route[i])] -
                                              paths.distance[static_cast<size_t>(route[i - 1])]));
  }
  motion.length = cumulative.back();
  motion.final_yaw = body_.yaw;
  if (motion.path.size() >= 2) {
    const Point3d& a = motion.path[motion.path.size() - 2];
    const Point3d& b = motion.path.back();
    if (Hypot(a, b) > 1e-9) motion.final_yaw = std::atan2(b.y - a.y, b.x - a.x);
  }
  if (Bernoulli(faults_.navigation_failure_rate)) {
    motion.fail_at = std::uniform_real_distribution<double>(0.2, 0.8)(rng_);
  }
  // Store the cumulative lengths in z of the path points (unused otherwise).
  for (size_t i = 0; i < motion.path.size(); ++i) motion.path[i].z = cumulative[i];
  const uint32_t id = motion.id;
  StartMotionLocked(std::move(motion));
  return id;
}

absl::StatusOr<uint32_t> SimRobot::WalkTo(BodyPose goal, absl::Time end_time) {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  if (absl::Status estopped = NotEstoppedLocked(now); !estopped.ok()) return estopped;
  if (!motors_on_ || !standing_) {
    return absl::FailedPreconditionError("the robot must be powered on and standing");
  }
  if (!std::isfinite(goal.x) || !std::isfinite(goal.y) || !std::isfinite(goal.yaw)) {
    return absl::InvalidArgumentError("the goal pose must be finite");
  }
  Motion motion;
  motion.id = next_command_++;
  motion.navigation = false;
  motion.start_odometer = odometer_;
  motion.started = now;
  motion.end_time = end_time;
  const Point3d here = {body_.x, body_.y, 0};
  const Point3d there = {goal.x, goal.y, 0};
  motion.length = Hypot(here, there);
  motion.path = {{here.x, here.y, 0}, {there.x, there.y, motion.length}};
  motion.final_yaw = goal.yaw;
  constexpr double kInPlaceM = 0.05;
  if (motion.length < kInPlaceM)
    turned_in_place_rad_ += std::abs(std::remainder(goal.yaw - body_.yaw, 2 * M_PI));
  const uint32_t id = motion.id;
  StartMotionLocked(std::move(motion));
  return id;
}

absl::Status SimRobot::SetTimeScale(double time_scale, bool pace_looks) {
  if (!(time_scale >= 0) || !std::isfinite(time_scale))
    return absl::InvalidArgumentError("time_scale must be >= 0 (0 = instant, 1 = real time)");
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  config_.time_scale = time_scale;
  config_.pace_looks = pace_looks;
  if (motion_.has_value() && motion_->status == MotionStatus::kInProgress && time_scale > 0) {
    // As if it had always run at the new speed: the part walked stays walked.
    const double travelled = odometer_ - motion_->start_odometer;
    motion_->started = now - absl::Seconds(travelled * time_scale / config_.walk_speed_mps);
  }
  return absl::OkStatus();
}

void SimRobot::AdvanceLocked(absl::Time now) {
  const std::optional<absl::Time> stopped = motors_on_ ? StoppedSinceLocked(now) : std::nullopt;
  const bool moving = motion_.has_value() && motion_->status == MotionStatus::kInProgress;
  if (moving) {
    absl::Time until = std::min(now, motion_->end_time);
    if (stopped.has_value()) until = std::min(until, *stopped);
    AdvanceMotionLocked(until);
    if (motion_->status == MotionStatus::kInProgress) {
      if (stopped.has_value()) {
        motion_->status = MotionStatus::kFailed;
        motion_->failure = MotionFailure::kEstopped;
      } else if (motion_->end_time <= now) {
        // Its client did not renew it in time: the robot stops, polled or not.
        motion_->status = MotionStatus::kFailed;
        motion_->failure = MotionFailure::kTimedOut;
      }
    }
  }
  if (stopped.has_value()) motors_on_ = standing_ = false;
}

void SimRobot::AdvanceMotionLocked(absl::Time until) {
  Motion& m = *motion_;
  double travelled = m.length;
  if (config_.time_scale > 0) {
    travelled = std::clamp(config_.walk_speed_mps * absl::ToDoubleSeconds(until - m.started) /
                               config_.time_scale,
                           0.0, m.length);
  }
  bool failed = false;
  if (m.fail_at >= 0 && travelled >= m.fail_at * m.length) {
    travelled = m.fail_at * m.length;
    failed = true;
  }
  // Position along the path at `travelled` (cumulative lengths are in the points' z).
  // Each segment walked so far is integrated on its own, so odometry sees the corners.
  size_t segment = 1;
  while (segment + 1 < m.path.size() && m.path[segment].z < travelled) {
    if (m.path[segment].z > m.odometry_travelled) {
      const Point3d& a = m.path[segment - 1];
      const Point3d& b = m.path[segment];
      MoveBodyLocked({b.x, b.y, Hypot(a, b) > 1e-9 ? std::atan2(b.y - a.y, b.x - a.x) : body_.yaw});
      m.odometry_travelled = b.z;
    }
    ++segment;
  }
  if (m.path.size() >= 2) {
    const Point3d& a = m.path[segment - 1];
    const Point3d& b = m.path[segment];
    const double span = b.z - a.z;
    const double f = span > 1e-12 ? std::clamp((travelled - a.z) / span, 0.0, 1.0) : 1.0;
    MoveBodyLocked({a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
                    Hypot(a, b) > 1e-9 ? std::atan2(b.y - a.y, b.x - a.x) : body_.yaw});
    m.odometry_travelled = travelled;
  }
  odometer_ = m.start_odometer + travelled;
  waypoint_.clear();
  if (failed) {
    m.status = MotionStatus::kFailed;
    m.failure = MotionFailure::kStuck;
  } else if (travelled >= m.length - 1e-12) {
    m.status = MotionStatus::kReached;
    if (m.navigation && !m.waypoints.empty()) waypoint_ = m.waypoints.back();
    MoveBodyLocked({m.path.empty() ? body_.x : m.path.back().x,
                    m.path.empty() ? body_.y : m.path.back().y, m.final_yaw});
  }
}

MotionFeedback SimRobot::FeedbackLocked(uint32_t id, bool navigation) {
  AdvanceLocked(absl::Now());
  MotionFeedback feedback;
  const Motion* m = nullptr;
  if (motion_.has_value() && motion_->id == id) {
    m = &*motion_;
  } else if (auto it = finished_motions_.find(id); it != finished_motions_.end()) {
    m = &it->second;
  }
  if (m == nullptr || m->navigation != navigation) {
    feedback.status = MotionStatus::kFailed;
    feedback.failure = MotionFailure::kUnknownCommand;
    return feedback;
  }
  feedback.status = m->status;
  feedback.failure = m->failure;
  feedback.remaining_m = m->status == MotionStatus::kReached
                             ? 0
                             : std::max(0.0, m->length - (odometer_ - m->start_odometer));
  // As GraphNav's remaining_route: the waypoints not yet reached, the goal last.
  if (m->status == MotionStatus::kInProgress) {
    const double travelled = odometer_ - m->start_odometer;
    for (size_t i = 0; i < m->waypoints.size(); ++i) {
      if (i >= m->waypoint_at.size() || m->waypoint_at[i] > travelled + 1e-9)
        feedback.remaining_route.push_back(m->waypoints[i]);
    }
  }
  return feedback;
}

MotionFeedback SimRobot::NavigationFeedback(uint32_t command_id) {
  std::lock_guard<std::mutex> lock(mu_);
  return FeedbackLocked(command_id, true);
}

MotionFeedback SimRobot::WalkFeedback(uint32_t command_id) {
  std::lock_guard<std::mutex> lock(mu_);
  return FeedbackLocked(command_id, false);
}

absl::Status SimRobot::SetHandPose(Point3d hand_in_body, double yaw, double pitch) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!motors_on_) return absl::FailedPreconditionError("motors are off: power on first");
  if (!std::isfinite(hand_in_body.x) || !std::isfinite(hand_in_body.y) ||
      !std::isfinite(hand_in_body.z) || !std::isfinite(yaw) || !std::isfinite(pitch)) {
    return absl::InvalidArgumentError("the hand pose must be finite");
  }
  if (std::hypot(hand_in_body.x, hand_in_body.y) > 1.2 || hand_in_body.z < 0.05 ||
      hand_in_body.z > 1.6) {
    return absl::InvalidArgumentError("the hand pose is out of the arm's reach");
  }
  hand_in_body_ = hand_in_body;
  hand_yaw_ = yaw;
  hand_pitch_ = pitch;
  arm_stowed_ = false;
  return absl::OkStatus();
}

absl::Status SimRobot::PointCameraAt(Point3d target) {
  Point3d hand;
  double body_yaw = 0;
  CameraPose from;
  {
    std::lock_guard<std::mutex> lock(mu_);
    AdvanceLocked(absl::Now());
    hand = hand_in_body_;
    body_yaw = body_.yaw;
    from = CameraPoseLocked();
  }
  const double dx = target.x - from.position.x, dy = target.y - from.position.y;
  const double yaw = std::atan2(dy, dx) - body_yaw;
  const double pitch = std::atan2(from.position.z - target.z, std::hypot(dx, dy));
  return SetHandPose(hand, yaw, pitch);
}

absl::Status SimRobot::Stow() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!held_object_.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the gripper holds the ", held_object_, ": carry it instead of stowing"));
  }
  hand_in_body_ = {0.55, 0, 0.55};
  hand_yaw_ = 0;
  hand_pitch_ = 0.35;
  arm_stowed_ = true;
  return absl::OkStatus();
}

absl::Status SimRobot::SetGripper(double open_fraction) {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  if (!motors_on_) return absl::FailedPreconditionError("motors are off: power on first");
  if (!std::isfinite(open_fraction))
    return absl::InvalidArgumentError("the gripper position must be finite");
  gripper_open_ = std::clamp(open_fraction, 0.0, 1.0);
  // The claw closes on what it holds; opened wider than the tool, it drops it.
  constexpr double kHeldOpenFraction = 0.35;
  if (held_object_.empty() || gripper_open_ <= kHeldOpenFraction) return absl::OkStatus();
  const Point3d hand = CameraPoseLocked().position;
  SimObject dropped{held_object_, "", {hand.x, hand.y, 0}, held_marker_};
  held_object_.clear();
  held_marker_ = -1;
  dropped.waypoint_id = NearestWaypointLocked(hand.x, hand.y);
  objects_.push_back(std::move(dropped));
  return absl::OkStatus();
}

absl::Status SimRobot::Ready() { return SetHandPose({0.75, 0, 0.75}, 0, 0.3); }

absl::Status SimRobot::Carry() { return SetHandPose({0.6, 0, 0.45}, 0, 0.6); }

CameraPose SimRobot::CameraPoseLocked() const {
  const double c = std::cos(body_.yaw), s = std::sin(body_.yaw);
  const Point3d position = {body_.x + c * hand_in_body_.x - s * hand_in_body_.y,
                            body_.y + s * hand_in_body_.x + c * hand_in_body_.y, hand_in_body_.z};
  return CameraPose::FromYawPitch(position, body_.yaw + hand_yaw_, hand_pitch_);
}

std::vector<SceneBox> SimRobot::SceneLocked() const {
  std::vector<SceneBox> boxes;
  for (const SimObject& o : objects_) {
    boxes.push_back({o.label, o.position, config_.object_size_m, o.marker_id});
  }
  return boxes;
}

void SimRobot::IndexMarkersLocked() {
  marker_of_label_.clear();
  marked_labels_.clear();
  lookalikes_of_.clear();
  for (const auto& [id, label] : world::MarkerLabels(world_)) {
    if (marker_of_label_.emplace(label, id).second) marked_labels_.push_back(label);
  }
  for (const auto& [a, b] : world_.lookalikes) {
    lookalikes_of_[a].push_back(b);
    lookalikes_of_[b].push_back(a);
  }
}

absl::Status SimRobot::SetMisreading(const SimConfig::Misreading& misreading) {
  if (absl::Status s = misreading.Validate(); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  config_.misreading = misreading;
  return absl::OkStatus();
}

SimConfig::Misreading SimRobot::misreading() const {
  std::lock_guard<std::mutex> lock(mu_);
  return config_.misreading;
}

std::vector<SceneBox> SimRobot::MisreadLocked(std::vector<SceneBox> boxes,
                                              const CameraPose& camera) {
  const SimConfig::Misreading& m = config_.misreading;
  const auto marker_of = [&](const std::string& label) {
    auto it = marker_of_label_.find(label);
    return it == marker_of_label_.end() ? -1 : it->second;
  };
  // Each frame draws anew, so another look (closer, from elsewhere) mostly reads right.
  std::vector<size_t> in_view;
  for (size_t i = 0; i < boxes.size(); ++i) {
    SceneBox& box = boxes[i];
    const Point3d centre = {box.base.x, box.base.y, box.base.z + box.size / 2};
    double u = 0, v = 0;
    const Point3d in_camera = camera.ToCamera(centre);
    if (!Project(config_.camera, camera, centre, &u, &v) || in_camera.z > 10 || u < 0 ||
        v < 0 || u >= config_.camera.width || v >= config_.camera.height) {
      continue;
    }
    in_view.push_back(i);
    auto partners = lookalikes_of_.find(box.label);
    // Told apart from close, as a detector tells look-alikes apart once it sees them in detail:
    // the full rate from kLookalikeFarM, none within kLookalikeNearM, in between in proportion.
    // An assumption of the simulator's, not measured on a real detector.
    constexpr double kLookalikeNearM = 1.0, kLookalikeFarM = 3.0;
    const double range = std::sqrt(in_camera.x * in_camera.x + in_camera.y * in_camera.y +
                                   in_camera.z * in_camera.z);
    const double confusable =
        std::clamp((range - kLookalikeNearM) / (kLookalikeFarM - kLookalikeNearM), 0.0, 1.0);
    if (partners != lookalikes_of_.end() && Bernoulli(m.lookalike_rate * confusable)) {
      const std::string& partner = partners->second[std::uniform_int_distribution<size_t>(
          0, partners->second.size() - 1)(rng_)];
      if (int id = marker_of(partner); id >= 0) box.marker_id = id;
    }
  }
  if (marked_labels_.size() < 2 || !Bernoulli(m.false_detection_rate)) return boxes;
  // A false detection: an object in view shows another label's marker, or, with none in view, a
  // stray marker lies on the ground 2–6 m ahead.
  if (!in_view.empty()) {
    SceneBox& box =
        boxes[in_view[std::uniform_int_distribution<size_t>(0, in_view.size() - 1)(rng_)]];
    std::string label;
    do {
      label = marked_labels_[std::uniform_int_distribution<size_t>(
          0, marked_labels_.size() - 1)(rng_)];
    } while (label == box.label);
    box.marker_id = marker_of(label);
    return boxes;
  }
  const Point3d ahead = camera.axis(2);
  const double flat = std::hypot(ahead.x, ahead.y);
  if (flat < 1e-6) return boxes;
  const double d = std::uniform_real_distribution<double>(2, 6)(rng_);
  const std::string& label =
      marked_labels_[std::uniform_int_distribution<size_t>(0, marked_labels_.size() - 1)(rng_)];
  boxes.push_back({"", {camera.position.x + d * ahead.x / flat,
                        camera.position.y + d * ahead.y / flat, 0},
                   config_.object_size_m, marker_of(label)});
  return boxes;
}

absl::StatusOr<Capture> SimRobot::CaptureHand() {
  std::vector<SceneBox> boxes;
  Capture capture;
  double noise = 0;
  uint64_t noise_seed = 0;
  double look_wall = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    AdvanceLocked(absl::Now());
    if (Bernoulli(faults_.image_error_rate)) {
      return absl::UnavailableError("image capture failed (injected fault)");
    }
    ++captures_;
    if (config_.pace_looks) look_wall = config_.look_seconds * config_.time_scale;
    capture.camera = config_.camera;
    capture.camera_pose = CameraPoseLocked();
    capture.time = absl::Now();
    boxes = MisreadLocked(SceneLocked(), capture.camera_pose);
    noise = config_.misreading.image_noise;
    if (noise > 0) noise_seed = rng_();
  }
  capture.view = Render(boxes, capture.camera, capture.camera_pose);
  if (noise > 0) {
    cv::Mat jitter(capture.view.rgb.size(), CV_16SC3);
    cv::RNG(noise_seed).fill(jitter, cv::RNG::NORMAL, 0, noise);
    cv::Mat noisy;
    capture.view.rgb.convertTo(noisy, CV_16SC3);
    noisy += jitter;
    noisy.convertTo(capture.view.rgb, CV_8UC3);  // saturating
  }
  if (look_wall > 0) absl::SleepFor(absl::Seconds(look_wall));
  return capture;
}

absl::StatusOr<uint32_t> SimRobot::PickAtPixel(const Capture& capture, double u, double v) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!motors_on_) return absl::FailedPreconditionError("motors are off: power on first");
  if (!std::isfinite(u) || !std::isfinite(v) || u < 0 || v < 0 || u >= capture.camera.width ||
      v >= capture.camera.height) {
    return absl::InvalidArgumentError("the pixel is outside the image");
  }
  AdvanceLocked(absl::Now());
  const uint32_t id = next_command_++;
  Grasp& grasp = grasps_[id];
  KeepNewestCommands(grasps_);
  const std::vector<SceneBox> boxes = SceneLocked();
  double distance = 0;
  const int hit = RayCastBox(boxes, capture.camera, capture.camera_pose, u, v, &distance);
  if (hit < 0) {
    grasp.failure = "no object at that pixel";
    return id;
  }
  const SimObject& object = objects_[static_cast<size_t>(hit)];
  if (std::hypot(object.position.x - body_.x, object.position.y - body_.y) >
      config_.grasp_reach_m) {
    grasp.failure = absl::StrCat(object.label, " is out of reach");
    return id;
  }
  if (!held_object_.empty()) {
    grasp.failure = absl::StrCat("already holding ", held_object_);
    return id;
  }
  if (!Bernoulli(config_.grasp_success_rate) && config_.grasp_success_rate < 1) {
    grasp.failure = "the grasp slipped";
    return id;
  }
  held_object_ = object.label;
  held_marker_ = object.marker_id;
  gripper_open_ = 0;
  objects_.erase(objects_.begin() + hit);
  grasp.status = MotionStatus::kReached;
  return id;
}

MotionFeedback SimRobot::PickFeedback(uint32_t command_id) {
  std::lock_guard<std::mutex> lock(mu_);
  MotionFeedback feedback;
  auto it = grasps_.find(command_id);
  if (it == grasps_.end()) {
    feedback.status = MotionStatus::kFailed;
    feedback.failure = MotionFailure::kUnknownCommand;
    return feedback;
  }
  feedback.status = it->second.status;
  feedback.grasp_failure = it->second.failure;
  return feedback;
}

absl::Status SimRobot::RenewMotion(uint32_t command_id, absl::Time end_time) {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  Motion* m = motion_.has_value() && motion_->id == command_id ? &*motion_ : nullptr;
  if (auto it = finished_motions_.find(command_id); m == nullptr && it != finished_motions_.end())
    m = &it->second;
  // One that reached its goal may be renewed (the client's renewal crossed the arrival); one that
  // stopped for any reason may not.
  if (m == nullptr || m->status == MotionStatus::kFailed) {
    return absl::NotFoundError(absl::StrCat(
        "command ", command_id, m == nullptr ? " is unknown" : " has ended",
        m == nullptr ? "" : absl::StrCat(" (", MotionFailureText(m->failure), ")"),
        ": it cannot be renewed"));
  }
  m->end_time = end_time;
  return absl::OkStatus();
}

BodyPose SimRobot::odom_body() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  return odom_body_;
}

BodyPose SimRobot::MapFromOdom(const BodyPose& in_odom) { return MapFromFrame(false, in_odom); }

BodyPose SimRobot::vision_body() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  return vision_body_;
}

BodyPose SimRobot::MapFromFrame(bool vision, const BodyPose& in_frame) {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  return Compose(Compose(body_, Inverse(vision ? vision_body_ : odom_body_)), in_frame);
}

BodyPose SimRobot::OdomFromMap(const BodyPose& in_map) {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  return Compose(Compose(odom_body_, Inverse(body_)), in_map);
}

bool SimRobot::localized() {
  std::lock_guard<std::mutex> lock(mu_);
  return localized_;
}

absl::Status SimRobot::LocalizeAtFiducial() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  double nearest = std::numeric_limits<double>::infinity();
  for (const SimObject& object : objects_) {
    if (object.marker_id >= 0)
      nearest =
          std::min(nearest, std::hypot(object.position.x - body_.x, object.position.y - body_.y));
  }
  if (std::optional<int> dock = graph_->IndexOf(dock_waypoint_)) {
    nearest = std::min(nearest, std::hypot(graph_->x(*dock) - body_.x, graph_->y(*dock) - body_.y));
  }
  if (nearest > config_.fiducial_range_m) {
    return absl::FailedPreconditionError(
        absl::StrFormat("no fiducial in view: the nearest is %.1f m away (range %.1f m)", nearest,
                        config_.fiducial_range_m));
  }
  localized_ = true;
  return absl::OkStatus();
}

absl::Status SimRobot::LocalizeNear(const std::string& waypoint_id, double max_distance_m) {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  std::optional<int> node = graph_->IndexOf(waypoint_id);
  if (!node.has_value())
    return absl::NotFoundError(absl::StrCat("unknown waypoint \"", waypoint_id, "\""));
  const double d = std::hypot(graph_->x(*node) - body_.x, graph_->y(*node) - body_.y);
  if (d > max_distance_m) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "the robot is not near %s: %.1f m from it (max %.1f m)", waypoint_id, d, max_distance_m));
  }
  localized_ = true;
  return absl::OkStatus();
}

void SimRobot::LoseLocalization() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  localized_ = false;
}

void SimRobot::Reboot() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  motion_.reset();
  motors_on_ = standing_ = false;
  access_->Forget();
  estop_->Forget(absl::Now());
  BootOdometryLocked(config_.seed);
}

BodyPose SimRobot::body() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  return body_;
}

CameraPose SimRobot::camera_pose() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  return CameraPoseLocked();
}

std::string SimRobot::current_waypoint() {
  std::lock_guard<std::mutex> lock(mu_);
  AdvanceLocked(absl::Now());
  return waypoint_.empty() ? NearestWaypointLocked() : waypoint_;
}

std::string SimRobot::NearestWaypointLocked() const { return NearestWaypointLocked(body_.x, body_.y); }

std::string SimRobot::NearestWaypointLocked(double x, double y) const {
  int best = 0;
  double best_distance = 1e300;
  for (int node = 0; node < graph_->size(); ++node) {
    const double d = std::hypot(graph_->x(node) - x, graph_->y(node) - y);
    if (d < best_distance) {
      best_distance = d;
      best = node;
    }
  }
  return graph_->id(best);
}

}  // namespace losae::sim
