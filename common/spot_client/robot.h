// The robot as the orchestrator sees it: connect, power on and stand, navigate to a waypoint, walk
// to a pose, point the hand camera, capture RGB-D, grasp at a pixel, stow, power off. Results are
// absl::Status carrying a RobotError kind (robot_error.h); no gRPC or proto types here.
// MakeGrpcRobot talks Boston Dynamics' Spot API to a real robot or to losae-spot-sim.
#ifndef LOSAE_COMMON_SPOT_CLIENT_ROBOT_H_
#define LOSAE_COMMON_SPOT_CLIENT_ROBOT_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/geometry/se3.h"
#include "common/spot_client/robot_error.h"

namespace losae::spot {

struct RobotConfig {
  // HOST:PORT; a real Spot listens on 443.
  std::string address = "127.0.0.1:50060";
  // TLS with this root CA (Boston Dynamics' robot.pem, or the simulator's CA); plaintext otherwise.
  bool tls = false;
  std::string root_ca_path;
  // Never logged.
  std::string username;
  std::string password;
  std::string client_name = "losae";
  absl::Duration rpc_timeout = absl::Seconds(10);
  absl::Duration navigate_timeout = absl::Minutes(10);
  absl::Duration command_timeout = absl::Seconds(30);
  absl::Duration lease_retain_period = absl::Seconds(2);
  absl::Duration token_refresh_period = absl::Hours(1);
  absl::Duration poll_period = absl::Milliseconds(100);
  // The software estop. kOwn: this client is the robot's estop endpoint (it replaces the robot's
  // estop configuration with its own endpoint and checks in every estop_timeout / 3), so the
  // robot cuts its motors within estop_timeout of this process dying or the link dropping.
  // kExternal: an operator's endpoint (the tablet, BD's estop_gui) holds the estop; this client
  // only reads it and refuses to power on while it is engaged.
  enum class EstopMode { kOwn, kExternal };
  EstopMode estop_mode = EstopMode::kOwn;
  absl::Duration estop_timeout = absl::Seconds(5);  // as BD's estop examples

  absl::Status Validate() const;
};

absl::Status ValidateEstopTimeout(absl::Duration timeout);
// "own" / "external", for flags and logs.
absl::StatusOr<RobotConfig::EstopMode> ParseEstopMode(const std::string& text);
const char* EstopModeName(RobotConfig::EstopMode mode);

// Fills username/password from LOSAE_ROBOT_USERNAME / LOSAE_ROBOT_PASSWORD, or the password from a
// file (first line) when `password_file` is set.
absl::Status LoadRobotCredentials(const std::string& password_file, RobotConfig* config);

struct Pose2 {
  double x = 0;
  double y = 0;
  double yaw = 0;
};

// The robot's estop as this client sees it.
struct EstopState {
  std::string mode;  // this client's: "own" or "external" (EstopModeName)
  bool stopped = true;
  std::string level;    // the robot's stop level: "NONE", "CUT", "SETTLE_THEN_CUT"
  std::string details;  // why it is stopped, as the robot says
  // Whether this client is one of the robot's endpoints (own mode, once registered), and its
  // keep-alive: when it last checked in, and what went wrong since (empty while it works).
  bool own_endpoint = false;
  std::optional<absl::Time> last_check_in;
  std::string keep_alive_problem;
};

struct RobotStatus {
  bool motors_on = false;
  bool estopped = false;
  EstopState estop;
  // Where GraphNav localizes the robot on its map: the nearest waypoint, and the body in the map's
  // seed frame. GraphNav localizes against the map, so this does not drift; odometry does, and its
  // frame starts wherever the robot booted.
  bool localized = false;
  std::string waypoint_id;
  Pose2 map_pose;
  Pose2 odom_pose;  // body in the odom frame, at the same time
  // The arm (ManipulatorState): whether the gripper holds something, and whether it is stowed.
  bool holding_item = false;
  bool arm_stowed = true;
  // Empty while the lease is held; otherwise why it was lost.
  std::string lease_problem;
};

// map_T_odom at the status's instant (its map and odom poses are of the same reading): how a pose
// in odometry, which drifts and starts wherever the robot booted, comes into the map.
geometry::Se3 MapFromOdom(const RobotStatus& status);

struct NavigationProgress {
  double remaining_m = 0;
  std::vector<std::string> remaining_route;
};

struct CameraImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;        // width * height * 3, RGB order
  std::vector<uint16_t> depth_mm;  // width * height, 0 = no reading
  double depth_scale = 1000;       // depth units per metre (ImageSource.depth_scale)
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // Camera (OpenCV axes: x right, y down, z forward) in the odom frame.
  geometry::Se3 odom_T_camera;
  absl::Time time;
};

// The robot's GraphNav map: waypoints with their positions in the recording's odometry frame, and
// undirected edges with their length (the edge's cost annotation when set, else its pose offset).
struct RobotMap {
  struct Waypoint {
    std::string id;
    std::string name;
    double x = 0;
    double y = 0;
  };
  struct Edge {
    std::string from;
    std::string to;
    double length = 0;
  };
  std::vector<Waypoint> waypoints;
  std::vector<Edge> edges;
};

class Robot {
 public:
  virtual ~Robot() = default;
  // Auth, directory, time sync, lease (kept alive in the background), and localization at the
  // nearest fiducial unless GraphNav is localized already. May be called again to start over.
  virtual absl::Status Connect() = 0;
  // Takes the body lease again after it was lost (refused while another client holds it).
  virtual absl::Status Reacquire() = 0;
  // Has GraphNav localize the robot again at the nearest fiducial in view (after it lost the
  // robot); kNotLocalized when none is in view.
  virtual absl::Status Relocalize() = 0;
  virtual absl::Status PowerOnAndStand() = 0;
  virtual absl::Status NavigateTo(
      const std::string& waypoint_id,
      const std::function<void(const NavigationProgress&)>& progress) = 0;
  // Straight to a pose in the odom frame (e.g. within reach of an object): convert from the map
  // with a Status() taken just before, as odometry drifts.
  virtual absl::Status WalkTo(const Pose2& goal) = 0;
  virtual absl::StatusOr<RobotStatus> Status() = 0;
  virtual absl::StatusOr<RobotMap> DownloadMap() = 0;
  // The hand pose in the body frame; the camera looks along the hand's x axis.
  virtual absl::Status SetHandPose(const geometry::Se3& body_T_hand) = 0;
  virtual absl::StatusOr<CameraImage> Capture() = 0;
  // Grasps what pixel (u, v) of the latest capture shows.
  virtual absl::Status GraspAtPixel(double u, double v) = 0;
  // Stowing is refused (kRejected) while the gripper holds something; carry it instead.
  virtual absl::Status Stow() = 0;
  // The arm low in front of the body, as the robot walks with what it holds.
  virtual absl::Status Carry() = 0;
  // Opens the claw: what it holds drops below the hand (put the hand low first). Then the arm
  // may stow.
  virtual absl::Status Release() = 0;
  virtual absl::Status PowerOff() = 0;
  // Returns the lease and stops the background work.
  virtual absl::Status Disconnect() = 0;
};

std::unique_ptr<Robot> MakeGrpcRobot(RobotConfig config);

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_ROBOT_H_
