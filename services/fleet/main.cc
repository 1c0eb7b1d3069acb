// losae-fleet: one farm's robots, each with its own orchestrator on a shared memory; splits a
// search between them (port 50055, metrics 9105).
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/config/flags.h"
#include "common/logging/log.h"
#include "common/runtime/metrics.h"
#include "common/runtime/server.h"
#include "common/store/database.h"
#include "services/fleet/service/fleet_service.h"

namespace {

// "name=host:port" or "host:port" (named robot-1, robot-2, … in order).
absl::StatusOr<std::vector<losae::fleet::FleetRobotConfig>> ParseRobots(
    const std::vector<std::string>& entries) {
  std::vector<losae::fleet::FleetRobotConfig> robots;
  std::set<std::string> names;
  std::vector<std::string> split;
  for (const std::string& given : entries) {
    for (absl::string_view e : absl::StrSplit(given, ',', absl::SkipWhitespace()))
      split.emplace_back(absl::StripAsciiWhitespace(e));
  }
  for (const std::string& entry : split) {
    losae::fleet::FleetRobotConfig robot;
    const size_t eq = entry.find('=');
    if (eq == std::string::npos) {
      robot.name = absl::StrCat("robot-", robots.size() + 1);
      robot.address = entry;
    } else {
      robot.name = entry.substr(0, eq);
      robot.address = entry.substr(eq + 1);
    }
    if (robot.name.empty() || robot.address.empty())
      return absl::InvalidArgumentError(absl::StrCat("--robots: \"", entry, "\" is not NAME=HOST:PORT"));
    if (!names.insert(robot.name).second)
      return absl::InvalidArgumentError(absl::StrCat("--robots: the name ", robot.name, " is given twice"));
    robots.push_back(std::move(robot));
  }
  if (robots.empty())
    return absl::InvalidArgumentError("--robots: no robot (NAME=HOST:PORT of each orchestrator)");
  return robots;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fleet = losae::fleet;
  losae::runtime::BlockShutdownSignals();
  losae::runtime::ServerOptions options =
      losae::runtime::DefaultServerOptions("fleet", 50055, 9105);
  std::vector<std::string> robot_entries;
  losae::orchestrator::ClientConfig reasoning;
  reasoning.channel.address = "127.0.0.1:50053";
  losae::runtime::ChannelOptions service_tls;  // the orchestrators' and reasoning's
  losae::runtime::AccessConfig access;
  std::string store_spec = "sqlite:fleet.db";
  std::string store_password_file;
  fleet::FleetSearchConfig config;
  losae::config::FlagSet flags(
      "losae-fleet",
      "Splits a search between a farm's robots, each driven by its own losae-orchestrator.");
  losae::runtime::AddServerFlags(flags, &options);
  flags.AddStringList("robots", &robot_entries,
                      "the fleet: NAME=HOST:PORT of each robot's orchestrator, comma-separated or "
                      "the flag repeated "
                      "(robot-1=10.0.0.21:50051,robot-2=10.0.0.22:50051)");
  flags.AddString("reasoning_addr", &reasoning.channel.address,
                  "losae-reasoning (the belief the split weighs)");
  losae::runtime::AddChannelFlags(flags, "service_", &service_tls, /*with_token=*/true);
  losae::runtime::AddAccessFlags(flags, &access);
  flags.AddString("store", &store_spec,
                  "where the fleet's episodes are kept: sqlite:PATH or postgresql://USER@HOST:PORT/DB "
                  "(a database of their own: the robots' episodes are their orchestrators')");
  flags.AddString("store_password_file", &store_password_file,
                  "file with the PostgreSQL password of --store");
  flags.AddDouble("walk_speed_mps", &config.time.walk_speed_mps,
                  "the split's time model for a robot that reports none (GetRobotStatus): walking speed");
  flags.AddDouble("scan_seconds_per_stop", &config.time.scan_seconds_per_stop,
                  "the split's time model: a stop's scan, fixed part");
  flags.AddDouble("scan_seconds_per_object", &config.time.scan_seconds_per_object,
                  "the split's time model: a stop's scan, per remembered object");
  flags.AddInt("max_rounds", &config.max_rounds,
               "at most this many splits per search (the first, then one per robot done or gone)");
  flags.AddInt("resplit_min_waypoints", &config.resplit_min_waypoints,
               "a robot done with its share: the others' unsearched places are split again when "
               "they are at least this many");
  losae::config::ParseOrExit(flags, argc, argv);
  losae::log::SetServiceName("fleet");
  absl::StatusOr<std::vector<fleet::FleetRobotConfig>> robots = ParseRobots(robot_entries);
  for (const absl::Status& s : {robots.status(), config.Validate()}) {
    if (s.ok()) continue;
    losae::log::Error("invalid configuration", {{"error", s}});
    return 2;
  }
  if (!store_password_file.empty()) {
    if (absl::Status s = losae::store::UsePasswordFile(store_password_file); !s.ok()) {
      losae::log::Error("invalid configuration", {{"error", s}});
      return 2;
    }
  }
  absl::StatusOr<std::unique_ptr<losae::orchestrator::EpisodeStore>> store =
      losae::orchestrator::EpisodeStore::Open(store_spec, "fleet");
  if (!store.ok()) {
    losae::log::Error("cannot open the store",
                      {{"store", losae::store::RedactedStoreSpec(store_spec)},
                       {"error", store.status()}});
    return 2;
  }
  if (absl::StatusOr<int> interrupted = (*store)->MarkInterrupted();
      interrupted.ok() && *interrupted > 0) {
    losae::log::Warning("fleet episodes interrupted by the last shutdown marked FAILED",
                        {{"count", *interrupted}});
  }
  reasoning.channel.tls_ca = service_tls.tls_ca;
  reasoning.channel.tls_cert = service_tls.tls_cert;
  reasoning.channel.tls_key = service_tls.tls_key;
  reasoning.channel.token_file = service_tls.token_file;
  absl::StatusOr<std::unique_ptr<losae::orchestrator::ReasoningClient>> reasoning_client =
      losae::orchestrator::MakeGrpcReasoningClient(reasoning);
  if (!reasoning_client.ok()) {
    losae::log::Error("cannot set up the reasoning client", {{"error", reasoning_client.status()}});
    return 2;
  }
  fleet::FleetDeps deps;
  deps.robots = *robots;
  for (const fleet::FleetRobotConfig& robot : *robots) {
    fleet::OrchestratorClientConfig client;
    client.channel = service_tls;
    client.channel.address = robot.address;
    absl::StatusOr<std::unique_ptr<fleet::RobotOrchestrator>> made =
        fleet::MakeGrpcRobotOrchestrator(client);
    if (!made.ok()) {
      losae::log::Error("cannot set up an orchestrator client",
                        {{"robot", robot.name}, {"error", made.status()}});
      return 2;
    }
    deps.orchestrators.push_back(*std::move(made));
  }
  deps.reasoning = *std::move(reasoning_client);
  deps.store = *std::move(store);
  absl::StatusOr<std::unique_ptr<losae::runtime::AccessGate>> gate =
      losae::runtime::AccessGate::Create(access, *losae::runtime::MetricsRegistry(),
                                         "losae.v1.FleetService");
  if (!gate.ok()) {
    losae::log::Error("access control", {{"error", gate.status()}});
    return 2;
  }
  deps.gate = gate->get();
  losae::log::Info("fleet", {{"robots", static_cast<int>(robots->size())}});
  fleet::FleetServiceImpl service(std::move(deps), config);
  options.reflection = losae::runtime::ServeReflection(access, options.reflection);
  return losae::runtime::RunServer(options,
                                   {losae::runtime::ServiceOf<losae::v1::FleetService>(&service)});
}
