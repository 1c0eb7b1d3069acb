// losae-orchestrator: exploration, FindObject episodes and the object memory; drives the robot
// (port 50051, metrics 9101).
#include "common/config/flags.h"
#include "common/logging/log.h"
#include "common/runtime/metrics.h"
#include "common/runtime/server.h"
#include "services/orchestrator/service/orchestrator_service.h"

int main(int argc, char** argv) {
  namespace orch = losae::orchestrator;
  losae::runtime::BlockShutdownSignals();
  losae::runtime::ServerOptions options =
      losae::runtime::DefaultServerOptions("orchestrator", 50051, 9101);
  losae::spot::RobotConfig robot;
  robot.client_name = "losae-orchestrator";
  std::string password_file;
  orch::ClientConfig reasoning{"127.0.0.1:50053"}, planning{"127.0.0.1:50054"},
      perception{"127.0.0.1:50052"};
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
  flags.AddString("reasoning_addr", &reasoning.address, "losae-reasoning");
  flags.AddString("planning_addr", &planning.address, "losae-planning");
  flags.AddString("perception_addr", &perception.address, "losae-perception");
  flags.AddString("db", &db_path, "SQLite file of the object memory and the episodes");
  flags.AddDouble("min_confidence", &config.episode.min_confidence,
                  "detection threshold during a search");
  flags.AddDouble("stop_mass", &config.episode.stop_mass,
                  "give up once the visited stops hold this probability");
  flags.AddDouble("miss_rate", &config.episode.miss_rate, "re-planning: the detector's miss rate");
  flags.AddDouble("found_prior_weight", &config.episode.found_prior_weight,
                  "weight of where a target was last found (0: ignore; evaluations use 0)");
  flags.AddDuration("found_half_life", &config.episode.found_prior_half_life,
                    "how fast the memory of where a target was found fades");
  flags.AddDuration("episode_deadline", &config.episode_deadline,
                    "an episode is cancelled after this long");
  flags.AddInt("sweep_steps", &config.explore.sweep_steps,
               "exploration: camera positions per 120° sweep");
  flags.AddInt("headings", &config.explore.headings, "exploration: body headings per waypoint");
  losae::config::ParseOrExit(flags, argc, argv);
  losae::log::SetServiceName("orchestrator");
  if (absl::Status s = config.Validate(); !s.ok()) {
    losae::log::Error("invalid configuration", {{"error", s}});
    return 2;
  }
  if (absl::Status s = losae::spot::LoadRobotCredentials(password_file, &robot); !s.ok()) {
    losae::log::Error("robot credentials", {{"error", s}});
    return 2;
  }
  absl::StatusOr<std::unique_ptr<orch::ObjectMemory>> memory = orch::ObjectMemory::Open(db_path);
  absl::StatusOr<std::unique_ptr<orch::EpisodeStore>> store = orch::EpisodeStore::Open(db_path);
  if (!memory.ok() || !store.ok()) {
    losae::log::Error("cannot open the database",
                      {{"error", memory.ok() ? store.status() : memory.status()}});
    return 2;
  }
  absl::StatusOr<int> interrupted = (*store)->MarkInterrupted();
  if (interrupted.ok() && *interrupted > 0) {
    losae::log::Warning("episodes interrupted by the last shutdown marked FAILED",
                        {{"count", *interrupted}});
  }
  orch::OrchestratorDeps deps{[robot] { return losae::spot::MakeGrpcRobot(robot); },
                              orch::MakeGrpcReasoningClient(reasoning),
                              orch::MakeGrpcPlanningClient(planning),
                              orch::MakeGrpcPerceptionClient(perception),
                              *std::move(memory),
                              *std::move(store)};
  orch::OrchestratorServiceImpl service(std::move(deps), config,
                                        *losae::runtime::MetricsRegistry());
  return losae::runtime::RunServer(
      options, {losae::runtime::ServiceOf<losae::v1::SearchOrchestrator>(&service)});
}
