// losae-planning: search-order planning on the waypoint graph (port 50054, metrics 9104).
#include "common/config/flags.h"
#include "common/runtime/access_gate.h"
#include "common/logging/log.h"
#include "common/runtime/server.h"
#include "services/planning/service/planning_service.h"

int main(int argc, char** argv) {
  losae::runtime::BlockShutdownSignals();
  losae::runtime::ServerOptions options =
      losae::runtime::DefaultServerOptions("planning", 50054, 9104);
  losae::planning::PlannerConfig config;
  losae::config::FlagSet flags("losae-planning",
                               "Plans the order in which the robot searches the waypoints.");
  losae::runtime::AddServerFlags(flags, &options);
  // Called by the orchestrator (and ops tools): per-client rate limits only if asked for.
  losae::runtime::AccessConfig access;
  access.rate_limit = false;
  losae::runtime::AddAccessFlags(flags, &access);
  flags.AddInt("max_waypoints", &config.max_waypoints, "largest graph accepted");
  flags.AddInt("max_stops", &config.max_stops, "most waypoints with objects accepted");
  flags.AddInt("exact_max_stops", &config.solver.exact_max_stops,
               "largest problem the exact solver takes (auto switches to heuristic above)");
  flags.AddInt("time_budget_ms", &config.solver.time_budget_ms,
               "default time budget of the heuristic solver");
  losae::config::ParseOrExit(flags, argc, argv);
  if (absl::Status status = config.Validate(); !status.ok()) {
    losae::log::SetServiceName("planning");
    losae::log::Error("invalid configuration", {{"error", status}});
    return 2;
  }
  losae::planning::PlanningServiceImpl service{losae::planning::Planner(config)};
  auto gate = losae::runtime::MakeAccessGate(access, "losae.v1.PlanningService", &options.reflection);
  if (!gate.ok()) return 2;
  service.set_gate(gate->get());
  return losae::runtime::RunServer(
      options, {losae::runtime::ServiceOf<losae::v1::PlanningService>(&service)});
}
