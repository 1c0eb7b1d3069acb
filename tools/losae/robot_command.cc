// losae robot status | navigate WAYPOINT | capture --out DIR — against losae-spot-sim or a real
// Spot (same flags), so an operator can check a robot before a search.
#include <cstdio>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/config/flags.h"
#include "common/spot_client/robot.h"
#include "nlohmann/json.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "tools/losae/command.h"

namespace losae::cli {
namespace {

int Fail(const char* what, const absl::Status& status) {
  std::fprintf(stderr, "losae robot %s: %s\n", what, std::string(status.message()).c_str());
  return 1;
}

int Status(spot::Robot& robot) {
  absl::StatusOr<spot::RobotStatus> status = robot.Status();
  if (!status.ok()) return Fail("status", status.status());
  std::printf("motors      %s\n", status->motors_on ? "on" : "off");
  std::printf("estop       %s%s (%s mode%s)\n", status->estopped ? "STOPPED" : "clear",
              status->estop.details.empty() ? "" : (": " + status->estop.details).c_str(),
              status->estop.mode.c_str(),
              status->estop.own_endpoint ? ", this client's endpoint" : "");
  std::printf("waypoint    %s\n",
              status->localized ? status->waypoint_id.c_str() : "(not localized)");
  if (status->localized) {
    std::printf("map pose    x %.2f m, y %.2f m, yaw %.1f deg\n", status->map_pose.x,
                status->map_pose.y, status->map_pose.yaw * 180 / M_PI);
  }
  std::printf("odom pose   x %.2f m, y %.2f m, yaw %.1f deg\n", status->odom_pose.x,
              status->odom_pose.y, status->odom_pose.yaw * 180 / M_PI);
  std::printf("lease       %s\n",
              status->lease_problem.empty() ? "held" : status->lease_problem.c_str());
  return 0;
}

int Navigate(spot::Robot& robot, const std::string& waypoint) {
  if (absl::Status s = robot.PowerOnAndStand(); !s.ok()) return Fail("navigate", s);
  absl::Status s = robot.NavigateTo(waypoint, [](const spot::NavigationProgress& p) {
    std::fprintf(stderr, "\r  %6.1f m to go, %zu waypoints   ", p.remaining_m,
                 p.remaining_route.size());
  });
  std::fputs("\n", stderr);
  if (!s.ok()) return Fail("navigate", s);
  std::printf("reached %s\n", waypoint.c_str());
  return Status(robot);
}

int Capture(spot::Robot& robot, const std::string& out_dir) {
  absl::StatusOr<spot::CameraImage> image = robot.Capture();
  if (!image.ok()) return Fail("capture", image.status());
  cv::Mat rgb(image->height, image->width, CV_8UC3, image->rgb.data());
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::Mat depth(image->height, image->width, CV_16UC1, image->depth_mm.data());
  const std::string color_path = out_dir + "/color.png";
  const std::string depth_path = out_dir + "/depth_mm.png";
  if (!cv::imwrite(color_path, bgr) || !cv::imwrite(depth_path, depth)) {
    return Fail("capture", absl::UnavailableError(absl::StrCat("cannot write into ", out_dir)));
  }
  auto pose_json = [](const geometry::Se3& pose) {
    return nlohmann::json{{"position", {pose.t.x, pose.t.y, pose.t.z}},
                          {"rotation_wxyz", {pose.q.w, pose.q.x, pose.q.y, pose.q.z}}};
  };
  nlohmann::json camera = {{"width", image->width},
                           {"height", image->height},
                           {"fx", image->fx},
                           {"fy", image->fy},
                           {"cx", image->cx},
                           {"cy", image->cy},
                           {"depth_scale", image->depth_scale},
                           {"odom_T_camera", pose_json(image->odom_T_camera)}};
  // Odometry drifts and starts wherever the robot booted; GraphNav's localization relates it to
  // the map, so that what the camera sees has a map position.
  absl::StatusOr<spot::RobotStatus> status = robot.Status();
  if (status.ok() && status->localized) {
    camera["map_T_camera"] = pose_json(spot::MapFromOdom(*status) * image->odom_T_camera);
  }
  std::ofstream(out_dir + "/camera.json") << camera.dump(2) << "\n";
  std::printf("wrote %s, %s and %s/camera.json (%dx%d)\n", color_path.c_str(), depth_path.c_str(),
              out_dir.c_str(), image->width, image->height);
  return 0;
}

}  // namespace

int RunRobotCommand(const CommandArgs& args) {
  spot::RobotConfig config;
  config.client_name = "losae-cli";
  std::string password_file;
  std::string out_dir;
  config::FlagSet flags("losae robot status|navigate WAYPOINT|capture --out DIR",
                        "Check a robot (or losae-spot-sim) before a search.");
  flags.AddString("addr", &config.address, "robot HOST:PORT (a real Spot: ROBOT_IP:443)");
  flags.AddBool("tls", &config.tls, "connect with TLS");
  flags.AddString("robot_ca", &config.root_ca_path, "root CA of the robot's certificate");
  flags.AddString("robot_username", &config.username, "user (default $LOSAE_ROBOT_USERNAME)");
  flags.AddString("robot_password_file", &password_file,
                  "file holding the password (default $LOSAE_ROBOT_PASSWORD)");
  flags.AddString("out", &out_dir, "capture: output directory");
  std::string estop_mode;
  flags.AddString("estop_mode", &estop_mode,
                  "own: this command is the robot's estop endpoint while it runs (it replaces the "
                  "robot's estop configuration; the motors are cut 5 s after it exits); external: "
                  "an operator's endpoint holds it. Default: external for status, own otherwise");
  bool help = false;
  absl::StatusOr<std::vector<std::string>> positional =
      ParseCommandFlags(flags, args, CommandEnvPrefix("robot"), &help);
  if (help) return 0;
  const std::string usage =
      "usage: losae robot status | navigate WAYPOINT | capture --out DIR  [--addr HOST:PORT]\n";
  if (!positional.ok() || positional->empty()) {
    std::fputs(positional.ok() ? usage.c_str()
                               : absl::StrCat(positional.status().message(), "\n", usage).c_str(),
               stderr);
    return 2;
  }
  const std::string verb = positional->front();
  if (!(verb == "status" && positional->size() == 1) &&
      !(verb == "navigate" && positional->size() == 2) &&
      !(verb == "capture" && positional->size() == 1 && !out_dir.empty())) {
    std::fputs(usage.c_str(), stderr);
    return 2;
  }
  if (absl::Status s = spot::LoadRobotCredentials(password_file, &config); !s.ok()) {
    return Fail(verb.c_str(), s);
  }
  // A status check must not take the robot's estop from whoever holds it.
  absl::StatusOr<spot::RobotConfig::EstopMode> mode = spot::ParseEstopMode(
      estop_mode.empty() ? (verb == "status" ? "external" : "own") : estop_mode);
  if (!mode.ok()) return Fail(verb.c_str(), mode.status());
  config.estop_mode = *mode;
  std::unique_ptr<spot::Robot> robot = spot::MakeGrpcRobot(config);
  if (absl::Status s = robot->Connect(); !s.ok()) return Fail(verb.c_str(), s);
  int code = verb == "status"     ? Status(*robot)
             : verb == "navigate" ? Navigate(*robot, (*positional)[1])
                                  : Capture(*robot, out_dir);
  if (absl::Status s = robot->Disconnect(); !s.ok() && code == 0) code = Fail(verb.c_str(), s);
  return code;
}

}  // namespace losae::cli
