// losae-spot-sim: the Spot API subset over a simulated farm (port 50060, metrics 9110).
#include <fstream>

#include "common/config/flags.h"
#include "common/runtime/access_gate.h"
#include "common/logging/log.h"
#include "common/runtime/server.h"
#include "services/spot_sim/service/sim_services.h"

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
  flags.AddDouble("time_scale", &config.time_scale,
                  "0 = instant motion (tests), 1 = real time, 0.1 = ten times faster");
  flags.AddDouble("walk_speed", &config.walk_speed_mps, "walking speed in m/s");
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
  absl::StatusOr<std::unique_ptr<losae::sim::SimRobot>> robot =
      losae::sim::SimRobot::Create(*std::move(world), config, start);
  if (!robot.ok()) {
    losae::log::Error("cannot start the simulation", {{"error", robot.status()}});
    return 2;
  }
  losae::log::Info("simulating", {{"world", (*robot)->world().name},
                                  {"waypoint", (*robot)->current_waypoint()},
                                  {"time_scale", config.time_scale}});
  losae::sim::SimServices services(robot->get(), check_authority);
  auto gate = losae::runtime::MakeAccessGate(access, "losae.v1.SimControl", &options.reflection);
  if (!gate.ok()) return 2;
  if (sim_control) services.EnableSimControl(gate->get());
  return losae::runtime::RunServer(options, services.Registrations());
}
