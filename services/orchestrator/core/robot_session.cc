#include "services/orchestrator/core/robot_session.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/geometry/pose_v1.h"
#include "common/logging/log.h"
#include "common/spot_client/robot_error.h"

namespace losae::orchestrator {
namespace {

double Hypot2(const geometry::Vec3& a, const geometry::Vec3& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace

absl::StatusOr<std::unique_ptr<RobotSession>> RobotSession::Start(
    std::unique_ptr<spot::Robot> robot, const RobotSessionConfig& config) {
  std::unique_ptr<RobotSession> session(new RobotSession(std::move(robot), config));
  if (absl::Status s = session->robot_->Connect(); !s.ok()) return s;
  if (absl::Status s = session->LoadMap(); !s.ok()) return s;
  if (absl::Status s = session->robot_->PowerOnAndStand(); !s.ok()) return s;
  return session;
}

absl::Status RobotSessionConfig::Validate() const {
  using NamedHand = std::pair<const char*, const geometry::Vec3&>;
  for (const auto& [name, hand] :
       {NamedHand{"explore", hand_in_body}, NamedHand{"scan", scan_hand_in_body},
        NamedHand{"close", close_hand_in_body}}) {
    if (!(hand.z >= 0.05 && hand.z <= 1.6)) {
      return absl::InvalidArgumentError(absl::StrCat(
          name, " hand height must be within 0.05..1.6 m above the body origin, got ", hand.z));
    }
  }
  if (!(body_height_m >= 0 && body_height_m <= 1.5))
    return absl::InvalidArgumentError("body_height_m must be within 0..1.5");
  if (odometry_period <= absl::ZeroDuration())
    return absl::InvalidArgumentError("odometry_period must be positive");
  if (!(body_half_length_m >= 0 && body_half_length_m <= 1.5))
    return absl::InvalidArgumentError("body_half_length_m must be within 0..1.5");
  if (navigation_attempts < 1)
    return absl::InvalidArgumentError("navigation_attempts must be at least 1");
  return absl::OkStatus();
}

RobotSession::~RobotSession() {
  if (config_.power_off_on_exit) {
    (void)Stow();
    if (absl::Status off = robot_->PowerOff(); !off.ok())
      log::Warning("could not power the robot off", {{"error", off}});
  }
  if (config_.return_lease_on_exit) {
    if (absl::Status returned = robot_->Disconnect(); !returned.ok())
      log::Info("the lease was not returned", {{"error", returned}});
  }
}

absl::Status RobotSession::LoadMap() {
  absl::StatusOr<spot::RobotMap> map = robot_->DownloadMap();
  if (!map.ok()) return map.status();
  std::vector<world::GraphNodeSpec> nodes;
  std::vector<world::GraphEdgeSpec> edges;
  graph_proto_.Clear();
  rooms_.clear();
  for (const spot::RobotMap::Waypoint& w : map->waypoints) {
    nodes.push_back({w.id, w.x, w.y});
    v1::Waypoint* out = graph_proto_.add_waypoints();
    out->set_id(w.id);
    out->set_x(w.x);
    out->set_y(w.y);
    // "w12 (tool storage)": the room in parentheses, as the map's recording named it.
    const size_t open = w.name.find(" (");
    if (open != std::string::npos && !w.name.empty() && w.name.back() == ')') {
      const std::string room = w.name.substr(open + 2, w.name.size() - open - 3);
      out->set_room(room);
      rooms_[room].push_back(w.id);
    }
  }
  for (const spot::RobotMap::Edge& e : map->edges) {
    edges.push_back({e.from, e.to, e.length});
    v1::Edge* out = graph_proto_.add_edges();
    out->set_from(e.from);
    out->set_to(e.to);
    out->set_length(e.length);
  }
  absl::StatusOr<world::WaypointGraph> graph =
      world::WaypointGraph::Create(std::move(nodes), edges);
  if (!graph.ok())
    return absl::FailedPreconditionError(
        absl::StrCat("the robot's map: ", graph.status().message()));
  graph_ = *std::move(graph);
  return absl::OkStatus();
}

namespace {

const absl::Status& StatusOf(const absl::Status& status) { return status; }
template <typename T>
absl::Status StatusOf(const absl::StatusOr<T>& result) {
  return result.status();
}

}  // namespace

template <typename Call>
auto RobotSession::Recovering(const Call& call) -> decltype(call()) {
  for (;;) {
    auto result = call();
    if (result.ok()) return result;
    std::optional<absl::Status> recovered = Recover(StatusOf(result));
    if (!recovered.has_value()) return result;
    if (!recovered->ok()) return *recovered;
  }
}

absl::StatusOr<spot::RobotStatus> RobotSession::Status() {
  return Recovering([&] { return robot_->Status(); });
}

absl::StatusOr<spot::RobotStatus> RobotSession::Locate() {
  absl::StatusOr<spot::RobotStatus> located =
      Recovering([&]() -> absl::StatusOr<spot::RobotStatus> {
        absl::StatusOr<spot::RobotStatus> status = robot_->Status();
        if (status.ok() && !status->localized) {
          return spot::MakeRobotError(spot::RobotError::kNotLocalized,
                                      "GraphNav does not know where the robot is on the map");
        }
        return status;
      });
  if (located.ok()) last_pose_ = located->map_pose;
  return located;
}

absl::Status RobotSession::StandIfPoweredOff() {
  absl::StatusOr<spot::RobotStatus> now = robot_->Status();
  if (!now.ok()) return now.status();
  return now->motors_on ? absl::OkStatus() : robot_->PowerOnAndStand();
}

std::optional<absl::Status> RobotSession::Recover(const absl::Status& failure) {
  const std::optional<spot::RobotError> kind = spot::RobotErrorOf(failure);
  if (!kind.has_value()) return std::nullopt;
  // The same fault again after its recovery failed: the error that says why it failed (the first
  // call to meet the fault may have been one whose error nobody reads).
  if (auto earlier = failed_recoveries_.find(*kind); earlier != failed_recoveries_.end())
    return earlier->second;
  const auto failed = [&](absl::string_view doing, const absl::Status& why) {
    absl::Status annotated = spot::MakeRobotError(
        *kind, absl::StrCat(failure.message(), "; ", doing, " failed: ", why.message()));
    failed_recoveries_[*kind] = annotated;
    return annotated;
  };
  switch (*kind) {
    case spot::RobotError::kLeaseLost: {
      if (lease_retakes_left_ <= 0) return std::nullopt;
      --lease_retakes_left_;
      log::Warning("the body lease was lost; taking it again", {{"error", failure}});
      if (absl::Status taken = robot_->Reacquire(); !taken.ok())
        return failed("taking it again", taken);
      // An estop that cut the motors meanwhile is the cause to report, as it is.
      if (absl::Status stood = StandIfPoweredOff(); !stood.ok()) return stood;
      return absl::OkStatus();
    }
    case spot::RobotError::kNotLocalized: {
      if (relocalizations_left_ <= 0) return std::nullopt;
      --relocalizations_left_;
      log::Warning("GraphNav lost the robot; localizing again at the nearest fiducial",
                   {{"error", failure}});
      if (absl::Status found = robot_->Relocalize(); !found.ok())
        return failed("localizing again at the nearest fiducial", found);
      log::Info("localized again at the nearest fiducial");
      return absl::OkStatus();
    }
    case spot::RobotError::kUnauthenticated: {
      if (logins_left_ <= 0) return std::nullopt;
      --logins_left_;
      log::Warning("the robot no longer knows this session (rebooted?); logging in again",
                   {{"error", failure}});
      // Log in, time sync, lease, localization at the nearest fiducial: the session from the start.
      if (absl::Status connected = robot_->Connect(); !connected.ok())
        return failed("logging in again", connected);
      if (absl::Status stood = StandIfPoweredOff(); !stood.ok()) return stood;
      log::Info("logged in again; the robot is powered on and localized");
      return absl::OkStatus();
    }
    default:
      return std::nullopt;
  }
}

absl::Status RobotSession::WalkToMapPose(const spot::RobotStatus& here, const spot::Pose2& goal) {
  const int logins = logins_left_;
  std::optional<spot::RobotStatus> located = here;
  return Moving([&]() -> absl::Status {
    if (logins_left_ != logins) {
      // Logged in again after a reboot: odometry started over in a new frame.
      absl::StatusOr<spot::RobotStatus> now = Locate();
      if (!now.ok()) return now.status();
      located = *now;
    }
    const geometry::Se3 odom_T_goal = spot::MapFromOdom(*located).Inverse() *
                                      geometry::Se3::FromYaw(goal.x, goal.y, 0, goal.yaw);
    return robot_->WalkTo({odom_T_goal.t.x, odom_T_goal.t.y, odom_T_goal.Yaw()});
  });
}

absl::StatusOr<geometry::Vec3> RobotSession::Position() {
  absl::StatusOr<spot::RobotStatus> here = Locate();
  if (!here.ok()) return here.status();
  return geometry::Vec3{here->map_pose.x, here->map_pose.y, 0};
}

absl::StatusOr<std::string> RobotSession::CurrentWaypoint() {
  absl::StatusOr<spot::RobotStatus> here = Locate();
  if (!here.ok()) return here.status();
  if (graph_->IndexOf(here->waypoint_id).has_value()) return here->waypoint_id;
  return graph_->id(NearestWaypoint(here->map_pose.x, here->map_pose.y));
}

int RobotSession::NearestWaypoint(double x, double y) const {
  int best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int node = 0; node < graph_->size(); ++node) {
    const double d = std::hypot(graph_->x(node) - x, graph_->y(node) - y);
    if (d < best_distance) {
      best_distance = d;
      best = node;
    }
  }
  return best;
}

std::vector<WalkOdometer::Corner> RobotSession::RouteAhead(const geometry::Vec3& here,
                                                         int goal) const {
  // GraphNav walks from the waypoint nearest the robot along the map's shortest route.
  const int from = NearestWaypoint(here.x, here.y);
  return Corners(graph_->RouteIds(graph_->From(from).RouteTo(goal)));
}

std::vector<WalkOdometer::Corner> RobotSession::Corners(const std::vector<std::string>& ids) const {
  std::vector<WalkOdometer::Corner> corners;
  for (const std::string& id : ids) {
    if (const std::optional<int> node = graph_->IndexOf(id))
      corners.push_back({id, graph_->x(*node), graph_->y(*node)});
  }
  return corners;
}

absl::Status RobotSession::NavigateTo(const std::string& waypoint_id,
                                      const WalkObserver& observer) {
  const std::optional<int> goal = graph_->IndexOf(waypoint_id);
  if (!goal.has_value())
    return absl::NotFoundError(
        absl::StrCat("waypoint \"", waypoint_id, "\" is not on the robot's map"));
  if (absl::Status ready = PrepareToWalk(); !ready.ok()) return ready;
  absl::Status last;
  for (int attempt = 1; attempt <= config_.navigation_attempts; ++attempt) {
    absl::StatusOr<spot::RobotStatus> start = Locate();
    if (!start.ok()) return start.status();
    WalkOdometer odometer(*start, RouteAhead({start->map_pose.x, start->map_pose.y, 0}, *goal));
    absl::Time last_report = absl::Now(), last_reading = absl::Now();
    const auto report = [&](const spot::NavigationProgress& feedback) {
      const bool report_due = observer.on_progress && absl::Now() - last_report >= observer.period;
      if (!report_due && absl::Now() - last_reading < config_.odometry_period) return;
      last_reading = absl::Now();
      absl::StatusOr<spot::RobotStatus> located = Locate();
      if (located.ok()) odometer.Reading(*located, Corners(feedback.remaining_route));
      if (!report_due) return;
      last_report = absl::Now();
      WalkProgress progress;
      if (located.ok()) progress.pose = located->map_pose;
      progress.remaining_m = feedback.remaining_m;
      progress.remaining_route = feedback.remaining_route;
      observer.on_progress(progress);
    };
    last = Moving([&] { return robot_->NavigateTo(waypoint_id, report); });
    if (absl::StatusOr<spot::RobotStatus> end = Locate(); end.ok()) odometer.End(*end, last.ok());
    distance_walked_ += odometer.walked_m();
    if (last.ok()) return last;
    // Not worth a second try: the robot cannot move at all.
    if (spot::StopsAllMotion(*spot::RobotErrorOf(last))) return last;
  }
  return last;
}

absl::Status RobotSession::WalkNear(const geometry::Vec3& target, double standoff_m) {
  absl::StatusOr<spot::RobotStatus> located = Locate();
  if (!located.ok()) return located.status();
  const geometry::Vec3 here = {located->map_pose.x, located->map_pose.y, 0};
  const double d = Hypot2(here, target);
  const double yaw = std::atan2(target.y - here.y, target.x - here.x);
  if (d <= standoff_m) return absl::OkStatus();
  if (absl::Status ready = PrepareToWalk(); !ready.ok()) return ready;
  const spot::Pose2 goal = {target.x - standoff_m * std::cos(yaw),
                            target.y - standoff_m * std::sin(yaw), yaw};
  WalkOdometer odometer(*located, {});  // a straight walk
  absl::Status status = WalkToMapPose(*located, goal);
  if (absl::StatusOr<spot::RobotStatus> end = Locate(); end.ok()) odometer.End(*end, status.ok());
  distance_walked_ += odometer.walked_m();
  return status;
}

absl::Status RobotSession::TurnTo(double yaw) {
  absl::StatusOr<spot::RobotStatus> here = Locate();
  if (!here.ok()) return here.status();
  return WalkToMapPose(*here, {here->map_pose.x, here->map_pose.y, yaw});
}

absl::Status RobotSession::SetHand(const geometry::Vec3& hand, double yaw_in_body, double pitch) {
  const double cy = std::cos(yaw_in_body), sy = std::sin(yaw_in_body);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  // Hand x forward along the view (pitched down by `pitch`), y to its left, z = x × y.
  const geometry::Vec3 x = {cp * cy, cp * sy, -sp};
  const geometry::Vec3 y = {-sy, cy, 0};
  const geometry::Vec3 z = {x.y * y.z - x.z * y.y, x.z * y.x - x.x * y.z, x.x * y.y - x.y * y.x};
  const geometry::Se3 body_T_hand =
      geometry::Se3::FromMatrix(hand, {x.x, y.x, z.x, x.y, y.y, z.y, x.z, y.z, z.z});
  return Moving([&] { return robot_->SetHandPose(body_T_hand); });
}

absl::Status RobotSession::LookAlong(double body_yaw, double pitch) {
  return SetHand(config_.hand_in_body, body_yaw, pitch);
}

absl::Status RobotSession::LookAt(const geometry::Vec3& target, double yaw_offset, bool close,
                                  double sideways_m, std::optional<double> hand_height_m) {
  geometry::Vec3 in_body = close ? config_.close_hand_in_body : config_.scan_hand_in_body;
  if (hand_height_m.has_value()) in_body.z = *hand_height_m - config_.body_height_m;
  absl::StatusOr<spot::RobotStatus> here = Locate();
  if (!here.ok()) return here.status();
  const spot::Pose2& body = here->map_pose;
  const geometry::Se3 map_T_body =
      geometry::Se3::FromYaw(body.x, body.y, config_.body_height_m, body.yaw);
  geometry::Vec3 hand = map_T_body.Apply(in_body);
  if (sideways_m != 0) {
    // To the left of the line of sight in the map.
    const double sight = std::atan2(target.y - hand.y, target.x - hand.x);
    hand.x -= std::sin(sight) * sideways_m;
    hand.y += std::cos(sight) * sideways_m;
  }
  return PointHandFrom(body, hand, target, yaw_offset);
}

absl::Status RobotSession::LookFrom(const geometry::Vec3& camera, const geometry::Vec3& target) {
  absl::StatusOr<spot::RobotStatus> here = Locate();
  if (!here.ok()) return here.status();
  return PointHandFrom(here->map_pose, camera, target, 0);
}

absl::Status RobotSession::PointHandFrom(const spot::Pose2& body, const geometry::Vec3& hand,
                                         const geometry::Vec3& target, double yaw_offset) {
  const geometry::Se3 map_T_body =
      geometry::Se3::FromYaw(body.x, body.y, config_.body_height_m, body.yaw);
  const double dx = target.x - hand.x, dy = target.y - hand.y, dz = target.z - hand.z;
  const double yaw = std::atan2(dy, dx) - body.yaw + yaw_offset;
  const double pitch = std::atan2(-dz, std::hypot(dx, dy));
  return SetHand(map_T_body.Inverse().Apply(hand), std::remainder(yaw, 2 * M_PI), pitch);
}

absl::StatusOr<v1::DetectRequest> RobotSession::Capture() {
  absl::StatusOr<spot::CameraImage> image = robot_->Capture();
  if (!image.ok()) return image.status();
  // The robot stands still while it looks: one localization relates the image's odom to the map.
  absl::StatusOr<spot::RobotStatus> here = Locate();
  if (!here.ok()) return here.status();
  const geometry::Se3 map_T_odom = spot::MapFromOdom(*here);
  v1::DetectRequest request;
  request.mutable_image()->set_format(v1::IMAGE_FORMAT_RAW_RGB_U8);
  request.mutable_image()->set_rows(image->height);
  request.mutable_image()->set_cols(image->width);
  request.mutable_image()->set_data(std::string(image->rgb.begin(), image->rgb.end()));
  std::string depth(image->depth_mm.size() * 2, '\0');
  for (size_t i = 0; i < image->depth_mm.size(); ++i) {
    depth[2 * i] = static_cast<char>(image->depth_mm[i] & 0xff);
    depth[2 * i + 1] = static_cast<char>(image->depth_mm[i] >> 8);
  }
  request.mutable_depth()->set_data(std::move(depth));
  request.mutable_depth()->set_rows(image->height);
  request.mutable_depth()->set_cols(image->width);
  request.mutable_depth()->set_depth_scale(image->depth_scale);
  v1::CameraIntrinsics* k = request.mutable_intrinsics();
  k->set_fx(image->fx);
  k->set_fy(image->fy);
  k->set_cx(image->cx);
  k->set_cy(image->cy);
  k->set_width(image->width);
  k->set_height(image->height);
  geometry::PoseToV1(map_T_odom * image->odom_T_camera, "map", request.mutable_camera_pose());
  return request;
}

absl::Status RobotSession::Grasp(double u, double v) {
  if (absl::Status picked = Moving([&] { return robot_->GraspAtPixel(u, v); }); !picked.ok())
    return picked;
  return Moving([&] { return robot_->Carry(); });
}

absl::Status RobotSession::PutDown() {
  if (absl::Status low = Moving([&] { return robot_->Carry(); }); !low.ok()) return low;
  if (absl::Status open = Moving([&] { return robot_->Release(); }); !open.ok()) return open;
  return Moving([&] { return robot_->Stow(); });
}

absl::Status RobotSession::Stow() {
  absl::StatusOr<spot::RobotStatus> status = Status();
  if (!status.ok()) return status.status();
  return PutArmAway(*status);
}

absl::Status RobotSession::PrepareToWalk() {
  absl::StatusOr<spot::RobotStatus> status = Status();
  if (!status.ok()) return status.status();
  if (!status->holding_item && status->arm_stowed) return absl::OkStatus();
  return PutArmAway(*status);
}

absl::Status RobotSession::PutArmAway(const spot::RobotStatus& status) {
  if (status.holding_item) return Moving([&] { return robot_->Carry(); });
  return Moving([&] { return robot_->Stow(); });
}

absl::Status RobotSession::Moving(const std::function<absl::Status()>& motion) {
  return Recovering(motion);
}

}  // namespace losae::orchestrator
