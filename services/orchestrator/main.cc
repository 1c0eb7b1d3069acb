// losae-orchestrator: exploration, FindObject episodes and the object memory; drives the robot
// (port 50051, metrics 9101).
#include <cstdlib>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "common/config/flags.h"
#include "common/logging/log.h"
#include "common/runtime/metrics.h"
#include "common/runtime/server.h"
#include "common/store/database.h"
#include "services/orchestrator/core/explorer.h"
#include "services/orchestrator/service/orchestrator_service.h"

int main(int argc, char** argv) {
  namespace orch = losae::orchestrator;
  losae::runtime::BlockShutdownSignals();
  losae::runtime::ServerOptions options =
      losae::runtime::DefaultServerOptions("orchestrator", 50051, 9101);
  losae::spot::RobotConfig robot;
  robot.client_name = "losae-orchestrator";
  std::string password_file;
  std::string side_views = "when_worth_it";
  std::string coverage = "every_waypoint";
  orch::ClientConfig reasoning, planning, perception;
  reasoning.channel.address = "127.0.0.1:50053";
  planning.channel.address = "127.0.0.1:50054";
  perception.channel.address = "127.0.0.1:50052";
  losae::runtime::ChannelOptions service_tls;  // the same CA and client certificate for all three
  losae::runtime::AccessConfig access;
  std::string db_path = "orchestrator.db";
  orch::OrchestratorConfig config;
  losae::config::FlagSet flags(
      "losae-orchestrator",
      "Explores the farm, remembers objects, and runs FindObject episodes on the robot.");
  losae::runtime::AddServerFlags(flags, &options);
  flags.AddString("robot_addr", &robot.address,
                  "the robot (a real Spot: ROBOT_IP:443) or losae-spot-sim");
  flags.AddBool("robot_tls", &robot.tls, "connect to the robot with TLS");
  flags.AddString("robot_ca", &robot.root_ca_path, "root CA of the robot's certificate");
  flags.AddString("robot_username", &robot.username, "robot user (default $LOSAE_ROBOT_USERNAME)");
  flags.AddString("robot_password_file", &password_file,
                  "file with the robot password (default $LOSAE_ROBOT_PASSWORD)");
  std::string estop_mode = "own";
  flags.AddString("estop_mode", &estop_mode,
                  "own: this orchestrator is the robot's estop endpoint (it replaces the robot's "
                  "estop configuration and checks in every estop_timeout / 3; the robot cuts its "
                  "motors when the check-ins stop); external: an operator's estop endpoint (the "
                  "tablet, BD's estop_gui) holds it, and power-on waits for it to allow");
  flags.AddDuration("estop_timeout", &robot.estop_timeout,
                    "own estop mode: the robot cuts its motors this long after the last check-in");
  flags.AddString("reasoning_addr", &reasoning.channel.address, "losae-reasoning");
  flags.AddString("planning_addr", &planning.channel.address, "losae-planning");
  flags.AddString("perception_addr", &perception.channel.address, "losae-perception");
  // The token too: planning, reasoning and perception configured with tokens require one.
  losae::runtime::AddChannelFlags(flags, "service_", &service_tls, /*with_token=*/true);
  losae::runtime::AddAccessFlags(flags, &access);
  flags.AddString("db", &db_path,
                  "SQLite file of the object memory, the episodes and what was learned (when "
                  "--store is not given)");
  std::string store_spec;
  flags.AddString("store", &store_spec,
                  "where the memory, the episodes, the map and what was learned are kept: "
                  "sqlite:PATH, or postgresql://USER@HOST:PORT/DB (one database a fleet's "
                  "orchestrators share; the password from the URI's password parameter or "
                  "$PGPASSWORD / ~/.pgpass / --store_password_file); default sqlite:<--db>");
  std::string store_password_file;
  flags.AddString("store_password_file", &store_password_file,
                  "file with the PostgreSQL password of --store (a compose or Kubernetes secret)");
  flags.AddDouble("min_confidence", &config.episode.min_confidence,
                  "detection threshold during a search");
  flags.AddDouble("stop_mass", &config.episode.search.stop_mass,
                  "below 1: give up once the searched stops hold this probability (an "
                  "ablation); 1, the default: NOT_FOUND only once every place was searched");
  flags.AddDouble("miss_rate", &config.episode.search.time.miss_rate,
                  "the detector's miss rate (the default search plans with it; re-planning)");
  flags.AddDouble("walk_speed_mps", &config.episode.search.time.walk_speed_mps,
                  "the default search's time model: walking speed");
  flags.AddDouble("scan_seconds_per_stop", &config.episode.search.time.scan_seconds_per_stop,
                  "the default search's time model: a stop's scan, fixed part");
  flags.AddDouble("scan_seconds_per_object", &config.episode.search.time.scan_seconds_per_object,
                  "the default search's time model: a stop's scan, per remembered object");
  flags.AddDouble("found_prior_weight", &config.episode.found_prior_weight,
                  "weight of where a target was last found (0: ignore; evaluations use 0)");
  flags.AddDuration("found_half_life", &config.episode.found_prior_half_life,
                    "how fast the memory of where a target was found fades");
  flags.AddDuration("episode_deadline", &config.episode_deadline,
                    "an episode is cancelled after this long");
  flags.AddInt("plan_budget_ms", &config.episode.plan_budget_ms,
               "heuristic planning budget per (re-)plan (0: the planning service's default)");
  flags.AddDouble("scan_parallax_m", &config.episode.search.looks.parallax_m,
                  "scan: two more looks at each object with the hand this far to either side "
                  "(0: none)");
  flags.AddDouble("scan_parallax_height_m", &config.episode.search.looks.parallax_height_m,
                  "scan: the hand's height above the ground for those looks");
  flags.AddDouble("scan_above_m", &config.episode.search.looks.above_m,
                  "scan: a remembered object near enough that its views stop below a shelf this "
                  "far above it gets one view aimed that high (0: none)");
  flags.AddBool("scan_face_objects", &config.episode.search.looks.face_objects,
                "scan: turn the body to face each remembered object before its views (the views "
                "then do not depend on the way the robot came; each turn takes time)");
  flags.AddDouble("scan_within_m", &config.episode.search.looks.within_m,
                  "scan: walk to within this distance of each remembered object before looking "
                  "(0: look from the waypoint)");
  flags.AddDouble("scan_neighbourhood_m", &config.episode.search.looks.neighbourhood_m,
                  "scan: the near ground this far round each remembered object is looked at too, "
                  "where the object's own views leave it out (0: only those views)");
  flags.AddDouble("side_view_distance_m", &config.episode.search.looks.side_view_distance_m,
                  "scan: side views this far from a remembered object (0: none)");
  flags.AddDouble("side_view_hidden_reach_m", &config.episode.search.looks.put_by_far_m,
                  "side views: what is left by a remembered object is reckoned to lie up to this "
                  "far from it, where the object may hide it from the waypoint's looks (0: no "
                  "such reckoning; the detector's miss rate alone)");
  flags.AddString("side_views", &side_views,
                  "when to look from beside remembered objects: second_pass | when_worth_it | every_stop | never");
  flags.AddBool("update_memory", &config.episode.update_memory,
                "every look of a search updates the object memory: what it shows is seen, what it "
                "should have shown and did not is missed; gone objects leave the belief (off: the "
                "memory is the exploration's)");
  flags.AddDouble("memory_half_life_hours", &config.episode.memory_trust.half_life_hours,
                  "a remembered object counts half as much as a neighbour for each this many "
                  "hours since it was last seen (the rest goes to the places nothing remembered "
                  "points at)");
  flags.AddDouble("memory_kept_per_miss", &config.episode.memory_trust.kept_per_miss,
                  "and this share of it for each stop in a row that should have seen it and did "
                  "not (1: misses do not lower it)");
  flags.AddInt("memory_gone_after_misses", &config.episode.memory_policy.gone_after_misses,
               "an object missed by this many stops' looks in a row is gone (left out of the "
               "belief)");
  flags.AddBool("confirm_finds", &config.episode.confirmation.enabled,
                "a detection of the target is a candidate until a second look from closer sees it "
                "there again (false: the first detection is the find)");
  flags.AddDouble("confirm_view_range_m", &config.episode.confirmation.view_range_m,
                  "the second look at a candidate: the camera this far from it, on the line it was "
                  "first seen along");
  flags.AddString("coverage", &coverage,
                  "what a search must have searched before NOT_FOUND when the request does not "
                  "say: every_waypoint | remembered_places");
  flags.AddDouble("calibration_exponent", &config.episode.calibration.exponent,
                  "the belief's calibration before a farm has its own: p^exponent (chosen on the "
                  "development farms, README)");
  flags.AddDouble("calibration_mix", &config.episode.calibration.mix,
                  "the belief's calibration before a farm has its own: share spread evenly");
  flags.AddBool("learn_times", &config.episode.learn_times,
                "learn the robot's time model from its walks, looks and finds (off: the "
                "documented defaults)");
  flags.AddBool("learn_calibration", &config.episode.learn_calibration,
                "learn this farm's calibration from its SUCCEEDED episodes (off: the global one)");
  flags.AddInt("calibration_min_episodes", &config.episode.calibration_min_episodes,
               "a farm's own calibration once this many SUCCEEDED episodes are kept");
  flags.AddDouble("unremembered_mass", &config.episode.search.unremembered_mass,
                  "the chance the search gives to the target lying by no remembered object "
                  "(spread over the waypoints; orders the looks round them)");
  flags.AddInt("found_image_max_bytes", &config.episode.found_image_max_bytes,
               "the picture of the find: a JPEG crop of at most this many bytes (0: none)");
  flags.AddDuration("live_event_period", &config.episode.live_event_period,
                    "while the robot walks, a live event (pose, route left, seconds left) at most "
                    "this often");
  flags.AddBool("robot_return_lease_on_exit", &config.robot.return_lease_on_exit,
                "on shutdown, return the body lease so that another client may take the robot");
  flags.AddBool("robot_power_off_on_exit", &config.robot.power_off_on_exit,
                "on shutdown, stow the arm, sit down and cut motor power first");
  flags.AddDouble("explore_hand_height_m", &config.robot.hand_in_body.z,
                  "exploration: the hand camera's height above the body origin");
  flags.AddDouble("close_hand_height_m", &config.robot.close_hand_in_body.z,
                  "grasping: the hand camera's height above the body origin, close up");
  flags.AddDouble("body_height_m", &config.robot.body_height_m,
                  "the body origin's height above the map's ground (0 in the simulator)");
  flags.AddDouble("body_half_length_m", &config.robot.body_half_length_m,
                  "from the body origin to the front of the body (margins are kept from there)");
  flags.AddDouble("scan_hand_height_m", &config.robot.scan_hand_in_body.z,
                  "scan: the hand camera's height above the body origin (high sees over the "
                  "remembered objects)");
  flags.AddInt("sweep_steps", &config.explore.sweep_steps,
               "exploration: camera positions per 120° sweep");
  flags.AddInt("headings", &config.explore.headings, "exploration: body headings per waypoint");
  bool raised_views = true;
  flags.AddBool("raised_views", &raised_views,
                "exploration: after the sweep, rings of views with the hand raised to the scan "
                "height at the ground near, a table and a shelf, as a search's look round "
                "(false: none, whatever --raised_rings says)");
  std::string raised_rings = losae::orchestrator::RaisedRingsText(config.explore.raised_rings);
  flags.AddString("raised_rings", &raised_rings,
                  "exploration: the raised rings, VIEWS/DISTANCE_M/HEIGHT_M,... (views at even "
                  "headings, each aimed that far out at that height; none: no rings)");
  flags.AddDouble("sweep_check_radius_m", &config.explore.check_radius_m,
                  "exploration with --update_memory: remembered objects this near a waypoint that "
                  "its sweep did not settle are looked at (0: none)");
  losae::config::ParseOrExit(flags, argc, argv);
  losae::log::SetServiceName("orchestrator");
  // The choices named by flags, parsed once into the search's spec.
  const auto parse_into = [](auto parsed, auto* out) {
    if (parsed.ok()) *out = *parsed;
    return parsed.status();
  };
  for (const absl::Status& s :
       {parse_into(losae::spot::ParseEstopMode(estop_mode), &robot.estop_mode),
        losae::spot::ValidateEstopTimeout(robot.estop_timeout),
        parse_into(losae::search::ParseSideViews(side_views), &config.episode.search.side_views),
        parse_into(losae::search::ParseCoverage(coverage), &config.episode.search.coverage),
        parse_into(losae::orchestrator::ParseRaisedRings(raised_views ? raised_rings : "none"),
                   &config.explore.raised_rings),
        config.Validate()}) {
    if (s.ok()) continue;
    losae::log::Error("invalid configuration", {{"error", s}});
    return 2;
  }
  if (absl::Status s = losae::spot::LoadRobotCredentials(password_file, &robot); !s.ok()) {
    losae::log::Error("robot credentials", {{"error", s}});
    return 2;
  }
  if (store_spec.empty()) store_spec = absl::StrCat("sqlite:", db_path);
  if (!store_password_file.empty()) {
    if (absl::Status s = losae::store::UsePasswordFile(store_password_file); !s.ok()) {
      losae::log::Error("invalid configuration", {{"error", s}});
      return 2;
    }
  }
  if (absl::StatusOr<losae::store::StoreSpec> parsed = losae::store::ParseStoreSpec(store_spec);
      !parsed.ok()) {
    losae::log::Error("invalid configuration", {{"error", parsed.status()}});
    return 2;
  }
  absl::StatusOr<std::unique_ptr<orch::ObjectMemory>> memory = orch::ObjectMemory::Open(store_spec);
  absl::StatusOr<std::unique_ptr<orch::EpisodeStore>> store =
      orch::EpisodeStore::Open(store_spec, robot.address);
  absl::StatusOr<std::unique_ptr<orch::LearnedStore>> learned =
      orch::LearnedStore::Open(store_spec);
  for (const absl::Status& s : {memory.status(), store.status(), learned.status()}) {
    if (s.ok()) continue;
    losae::log::Error("cannot open the store",
                      {{"store", losae::store::RedactedStoreSpec(store_spec)}, {"error", s}});
    return 2;
  }
  config.episode.robot_key = robot.address;
  absl::StatusOr<int> interrupted = (*store)->MarkInterrupted();
  if (interrupted.ok() && *interrupted > 0) {
    losae::log::Warning("episodes interrupted by the last shutdown marked FAILED",
                        {{"count", *interrupted}});
  }
  for (orch::ClientConfig* client : {&reasoning, &planning, &perception}) {
    client->channel.tls_ca = service_tls.tls_ca;
    client->channel.tls_cert = service_tls.tls_cert;
    client->channel.tls_key = service_tls.tls_key;
    client->channel.token_file = service_tls.token_file;
  }
  auto reasoning_client = orch::MakeGrpcReasoningClient(reasoning);
  auto planning_client = orch::MakeGrpcPlanningClient(planning);
  auto perception_client = orch::MakeGrpcPerceptionClient(perception);
  for (const absl::Status& s :
       {reasoning_client.status(), planning_client.status(), perception_client.status()}) {
    if (!s.ok()) {
      losae::log::Error("cannot set up the service clients", {{"error", s}});
      return 2;
    }
  }
  absl::StatusOr<std::unique_ptr<losae::runtime::AccessGate>> gate =
      losae::runtime::AccessGate::Create(access, *losae::runtime::MetricsRegistry(),
                                         "losae.v1.SearchOrchestrator");
  if (!gate.ok()) {
    losae::log::Error("access control", {{"error", gate.status()}});
    return 2;
  }
  orch::OrchestratorDeps deps{[robot] { return losae::spot::MakeGrpcRobot(robot); },
                              *std::move(reasoning_client),
                              *std::move(planning_client),
                              *std::move(perception_client),
                              *std::move(memory),
                              *std::move(store),
                              *std::move(gate),
                              *std::move(learned)};
  orch::OrchestratorServiceImpl service(std::move(deps), config,
                                        *losae::runtime::MetricsRegistry());
  options.reflection = losae::runtime::ServeReflection(access, options.reflection);
  return losae::runtime::RunServer(
      options, {losae::runtime::ServiceOf<losae::v1::SearchOrchestrator>(&service)});
}
