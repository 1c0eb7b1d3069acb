// losae-spot-sim: the Spot API subset over a simulated farm (port 50060, metrics 9110); with
// --robots N, N robots on the one farm, each on its own port.
#include <csignal>
#include <fstream>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

#include "common/config/flags.h"
#include "common/runtime/access_gate.h"
#include "common/logging/log.h"
#include "common/runtime/server.h"
#include "services/spot_sim/service/sim_services.h"

namespace {

// Each robot's start waypoint: the listed ones, else robot 0 at `start` and robot k spread over
// the world's waypoints.
absl::StatusOr<std::vector<std::string>> FleetStarts(const losae::world::World& world, int robots,
                                                     const std::string& start,
                                                     const std::string& listed) {
  if (robots < 1 || robots > 16) {
    return absl::InvalidArgumentError(
        absl::StrCat("--robots must be within 1..16, not ", robots));
  }
  if (!listed.empty()) {
    std::vector<std::string> starts = absl::StrSplit(listed, ',');
    if (static_cast<int>(starts.size()) != robots) {
      return absl::InvalidArgumentError(absl::StrCat("--fleet_starts names ", starts.size(),
                                                     " waypoints for ", robots, " robots"));
    }
    return starts;
  }
  std::vector<std::string> starts = {start};
  const size_t waypoints = world.waypoints.size();
  for (int k = 1; k < robots; ++k) {
    starts.push_back(world.waypoints[static_cast<size_t>(k) * waypoints / robots].id);
  }
  return starts;
}

}  // namespace

int main(int argc, char** argv) {
  losae::runtime::BlockShutdownSignals();
  losae::runtime::ServerOptions options =
      losae::runtime::DefaultServerOptions("spot-sim", 50060, 9110);
  losae::sim::SimConfig config;
  std::string world_path = "tools/worlds/campus_farm.json";
  std::string start;
  std::string password_file;
  losae::config::FlagSet flags("losae-spot-sim", "Serves the Spot API over a simulated farm.");
  losae::runtime::AddServerFlags(flags, &options);
  bool sim_control = false;
  flags.AddBool("sim_control", &sim_control,
                "serve losae.v1.SimControl (staging, faults, estop, reboot, ground truth): for "
                "tests and evaluations; with --auth_tokens_file it needs one of its tokens");
  losae::runtime::AccessConfig access;  // of SimControl; the Spot API has the robot's own login
  access.rate_limit = false;
  losae::runtime::AddAccessFlags(flags, &access);
  flags.AddString("world", &world_path, "world file (DESIGN §4)");
  flags.AddString("start", &start, "start waypoint (default: the world's first)");
  int robots = 1;
  flags.AddInt("robots", &robots,
               "robots on the one farm (1..16): robot k serves the Spot API on --port + k (all on "
               "free ports with --port 0; metrics on the first's), with its own pose, login, lease, "
               "estop, odometry and faults; objects placed once are there for all");
  std::string fleet_starts;
  flags.AddString("fleet_starts", &fleet_starts,
                  "with --robots: each robot's start waypoint, comma-separated (default: robot 0 "
                  "at --start, robot k at the world's waypoint k * W / N)");
  flags.AddDouble("time_scale", &config.time_scale,
                  "0 = instant motion (tests), 1 = real time, 0.1 = ten times faster");
  flags.AddDouble("walk_speed", &config.walk_speed_mps, "walking speed in m/s");
  flags.AddDouble("look_seconds", &config.look_seconds,
                  "a hand image's share of the simulated clock (aim and capture)");
  flags.AddDouble("turn_rate_rad_s", &config.turn_rate_rad_s,
                  "a turn in place's rate on the simulated clock (|Δyaw| / rate seconds)");
  flags.AddBool("pace_looks", &config.pace_looks,
                "with --time_scale > 0, each hand image also takes look_seconds × time_scale of "
                "wall time (off: captures are immediate)");
  flags.AddUint64("seed", &config.seed, "seed of the fault and grasp randomness");
  flags.AddString("username", &config.username, "the robot user name");
  flags.AddSecret("password", &config.password, "the robot password (prefer --password_file)");
  flags.AddString("password_file", &password_file, "file holding the robot password");
  flags.AddDuration("lease_timeout", &config.lease_timeout,
                    "a lease not retained for this long is revoked");
  flags.AddDouble("grasp_success_rate", &config.grasp_success_rate, "chance that a grasp holds");
  std::string odometry_origin = "random";
  bool check_authority = true;
  flags.AddBool("check_authority", &check_authority,
                "refuse calls whose :authority is not their service's, as the robot's proxy does "
                "(grpcurl: -authority graph-nav.spot.robot)");
  flags.AddDouble("odometry_drift", &config.odometry_drift,
                  "odometry's error as a fraction of the distance walked (0 = exact)");
  flags.AddDouble("odometry_yaw_drift_deg_per_m", &config.odometry_yaw_drift_deg_per_m,
                  "odometry's heading error per metre walked");
  flags.AddString("odometry_origin", &odometry_origin,
                  "random: odometry's frame starts anywhere in the map at boot (as on a robot); "
                  "zero: at the map's origin");
  flags.AddDouble(
      "fiducial_range_m", &config.fiducial_range_m,
      "GraphNav localizes at a fiducial (an object's marker or the boot dock) this close");
  flags.AddDouble("false_detection_rate", &config.misreading.false_detection_rate,
                  "per frame, the chance that one object in view shows another label's marker (a "
                  "false detection; with none in view, a stray marker on the ground ahead)");
  flags.AddDouble("lookalike_rate", &config.misreading.lookalike_rate,
                  "per frame and object of one of the world's lookalikes pairs, the chance it "
                  "shows its partner's marker");
  flags.AddDouble("image_noise", &config.misreading.image_noise,
                  "pixel noise on every frame (standard deviation, grey levels): the detector's "
                  "confidence wavers with it");
  flags.AddBool("estop_required", &config.estop_required,
                "as a robot out of the box: motor power needs a registered estop endpoint "
                "checked in within its timeout (false: an empty estop configuration allows power)");
  int clock_skew_ms = 0;
  flags.AddInt("clock_skew_ms", &clock_skew_ms,
              "the robot's clock against this host's, in ms (robot = host + skew): clients must "
              "estimate it by time sync and correct their commands' end times");
  losae::config::ParseOrExit(flags, argc, argv);
  config.clock_skew = absl::Milliseconds(clock_skew_ms);
  if (odometry_origin != "random" && odometry_origin != "zero") {
    losae::log::Error(
        "invalid configuration",
        {{"error", "--odometry_origin must be random or zero, not \"" + odometry_origin + "\""}});
    return 2;
  }
  config.random_odometry_origin = odometry_origin == "random";
  if (absl::Status status = losae::runtime::ConfigureProcess(options); !status.ok()) {
    losae::log::Error("invalid configuration", {{"error", status}});
    return 2;
  }
  if (!password_file.empty()) {
    std::ifstream in(password_file);
    if (!in || !std::getline(in, config.password)) {
      losae::log::Error("cannot read the password file", {{"path", password_file}});
      return 2;
    }
  }
  absl::StatusOr<losae::world::World> world = losae::world::LoadWorldFile(world_path);
  if (!world.ok()) {
    losae::log::Error("invalid world", {{"error", world.status()}});
    return 2;
  }
  absl::StatusOr<std::vector<std::string>> starts =
      FleetStarts(*world, robots, start, fleet_starts);
  if (!starts.ok()) {
    losae::log::Error("invalid configuration", {{"error", starts.status()}});
    return 2;
  }
  absl::StatusOr<std::vector<std::unique_ptr<losae::sim::SimRobot>>> fleet =
      losae::sim::SimRobot::CreateFleet(*std::move(world), config, *starts);
  if (!fleet.ok()) {
    losae::log::Error("cannot start the simulation", {{"error", fleet.status()}});
    return 2;
  }
  auto gate = losae::runtime::MakeAccessGate(access, "losae.v1.SimControl", &options.reflection);
  if (!gate.ok()) return 2;
  std::vector<std::unique_ptr<losae::sim::SimServices>> services;
  std::vector<std::unique_ptr<losae::runtime::Server>> servers;
  for (size_t k = 0; k < fleet->size(); ++k) {
    losae::sim::SimRobot* robot = (*fleet)[k].get();
    losae::log::Info("simulating", {{"robot", static_cast<int>(k)},
                                    {"serial", robot->serial_number()},
                                    {"world", robot->world().name},
                                    {"waypoint", robot->current_waypoint()},
                                    {"time_scale", config.time_scale}});
    services.push_back(std::make_unique<losae::sim::SimServices>(robot, check_authority));
    if (sim_control) services.back()->EnableSimControl(gate->get());
    losae::runtime::ServerOptions own = options;
    if (k > 0) {
      if (own.port != 0) own.port += static_cast<int>(k);
      own.metrics_port = -1;
    }
    absl::StatusOr<std::unique_ptr<losae::runtime::Server>> server =
        losae::runtime::Server::Start(own, services.back()->Registrations());
    if (!server.ok()) {
      losae::log::Error("server failed to start", {{"robot", static_cast<int>(k)},
                                                   {"error", server.status()}});
      return 1;
    }
    losae::log::Info("listening", {{"robot", static_cast<int>(k)},
                                   {"bind", own.bind},
                                   {"tls", !own.tls_cert.empty()},
                                   {"mtls", !own.tls_client_ca.empty()},
                                   {"port", (*server)->port()},
                                   {"metrics_port", (*server)->metrics_port()}});
    servers.push_back(*std::move(server));
  }
  const int signal_number = losae::runtime::WaitForShutdownSignal();
  losae::log::Info("shutting down", {{"signal", signal_number == SIGTERM ? "SIGTERM" : "SIGINT"}});
  for (auto& server : servers) server->Shutdown(options.shutdown_grace);
  losae::log::Info("stopped");
  return 0;
}
