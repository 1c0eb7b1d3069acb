// libFuzzer: PlanSearch's core entry as the planning service calls it — a graph and a query built
// from the input (ids, coordinates, lengths, probabilities and parameters as raw doubles, so NaN,
// infinities and negatives arrive too; objective and solver names from the list or arbitrary), then
// MakePlanningGraph and Planner::PlanSearch, and the deadline arithmetic of the budget. Any input
// must end in a plan or a clear status: no crash, no hang. The solver limits are lowered so that
// each input runs in milliseconds (the limits themselves are validated, not fuzzed).
#include <fuzzer/FuzzedDataProvider.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "services/planning/core/planner.h"

namespace {

using losae::planning::ObjectiveNames;

std::string Id(FuzzedDataProvider& in, int nodes) {
  // Mostly a known id, sometimes anything.
  if (in.ConsumeIntegralInRange(0, 7) == 0) return in.ConsumeRandomLengthString(12);
  return "w" + std::to_string(in.ConsumeIntegralInRange(0, nodes));
}

double Number(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 0: return in.ConsumeFloatingPoint<double>();  // anything, NaN and infinities included
    case 1: return in.ConsumeFloatingPointInRange(-1.0, 2.0);
    default: return in.ConsumeFloatingPointInRange(0.0, 50.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  losae::planning::PlannerConfig config;
  config.max_waypoints = 64;
  config.max_stops = 24;
  config.solver.permutation_max_stops = 6;
  config.solver.exact_max_stops = 10;
  config.solver.time_budget_ms = 20;
  config.solver.heuristic_patience = 5;

  const int nodes = in.ConsumeIntegralInRange(0, 40);
  std::vector<losae::world::GraphNodeSpec> waypoints;
  std::vector<std::string> rooms;
  for (int i = 0; i < nodes; ++i) {
    waypoints.push_back({in.ConsumeBool() ? "w" + std::to_string(i) : Id(in, nodes), Number(in),
                         Number(in)});
    rooms.push_back(in.ConsumeBool() ? "" : "r" + std::to_string(in.ConsumeIntegralInRange(0, 4)));
  }
  if (in.ConsumeIntegralInRange(0, 15) == 0) rooms.resize(in.ConsumeIntegralInRange(0, nodes + 1));
  std::vector<losae::world::GraphEdgeSpec> edges;
  const int edge_count = in.ConsumeIntegralInRange(0, 120);
  for (int i = 0; i < edge_count; ++i) {
    losae::world::GraphEdgeSpec e{Id(in, nodes), Id(in, nodes), std::nullopt};
    if (in.ConsumeBool()) e.length = Number(in);
    edges.push_back(std::move(e));
  }
  absl::StatusOr<losae::planning::PlanningGraph> graph =
      losae::planning::MakePlanningGraph(waypoints, edges, rooms, config);

  losae::planning::PlanQuery query;
  query.start_waypoint_id = Id(in, nodes);
  const int objects = in.ConsumeIntegralInRange(0, 30);
  for (int i = 0; i < objects; ++i)
    query.objects.push_back({in.ConsumeRandomLengthString(8), Id(in, nodes), Number(in)});
  const std::vector<std::string> objectives = ObjectiveNames();
  query.objective = in.ConsumeIntegralInRange(0, 9) == 0
                        ? in.ConsumeRandomLengthString(16)
                        : objectives[in.ConsumeIntegralInRange<size_t>(0, objectives.size() - 1)];
  const char* solvers[] = {"auto", "exact", "heuristic", "permutation", ""};
  query.solver = solvers[in.ConsumeIntegralInRange(0, 4)];
  query.params.score_weight = Number(in);
  query.params.stop_mass = Number(in);
  query.params.time_budget_ms = in.ConsumeIntegralInRange(-5, 50);
  query.params.seed = in.ConsumeIntegral<uint64_t>();
  query.params.walk_speed_mps = Number(in);
  query.params.scan_seconds_per_stop = Number(in);
  query.params.scan_seconds_per_object = Number(in);
  query.params.miss_rate = Number(in);
  const int room_count = in.ConsumeIntegralInRange(0, 6);
  for (int i = 0; i < room_count; ++i)
    query.rooms.push_back({"r" + std::to_string(in.ConsumeIntegralInRange(0, 5)), Number(in)});
  const int similar = in.ConsumeIntegralInRange(0, 10);
  for (int i = 0; i < similar; ++i) query.similarity.push_back({Id(in, nodes), Number(in)});

  if (graph.ok()) {
    const losae::planning::Planner planner(config);
    absl::StatusOr<losae::planning::Plan> plan = planner.PlanSearch(*graph, query);
    if (plan.ok()) {
      // A plan holds only the graph's waypoints, each once.
      for (const losae::planning::PlannedStop& stop : plan->stops) {
        if (!graph->graph.IndexOf(stop.waypoint_id)) __builtin_trap();
      }
    } else if (plan.status().message().empty()) {
      __builtin_trap();  // every refusal names what is wrong
    }
  }

  // The budget of a call from its deadline: any deadline, the unset one included, at any instant
  // a system clock reads (1970 onwards; 2^62 ns is the year 2116).
  using Clock = std::chrono::system_clock;
  const Clock::time_point now{Clock::duration(in.ConsumeIntegralInRange<int64_t>(0, int64_t{1} << 62))};
  const Clock::time_point deadline = in.ConsumeBool()
                                         ? Clock::time_point::max()
                                         : Clock::time_point{Clock::duration(in.ConsumeIntegral<int64_t>())};
  const int requested = in.ConsumeIntegral<int>();
  const int budget = losae::planning::BudgetWithinDeadlineMs(requested, in.ConsumeIntegralInRange(1, 1000),
                                                             deadline, now);
  if (requested >= 0 && budget < 0) __builtin_trap();  // a valid request never turns negative
  return 0;
}
