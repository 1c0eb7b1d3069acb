#include "services/planning/service/planning_service.h"

#include <algorithm>
#include <chrono>

#include "common/logging/log.h"
#include "common/runtime/grpc_status.h"
#include "grpcpp/server_context.h"

namespace losae::planning {

absl::StatusOr<PlanningInput> FromProto(const v1::PlanSearchRequest& request,
                                        const PlannerConfig& config) {
  const auto& waypoints = request.graph().waypoints();
  if (waypoints.size() > config.max_waypoints) {
    return absl::InvalidArgumentError(absl::StrCat(
        "graph has ", waypoints.size(), " waypoints; the limit is ", config.max_waypoints));
  }
  std::vector<world::GraphNodeSpec> nodes;
  std::vector<std::string> rooms;
  nodes.reserve(static_cast<size_t>(waypoints.size()));
  rooms.reserve(static_cast<size_t>(waypoints.size()));
  for (const v1::Waypoint& w : waypoints) {
    nodes.push_back({w.id(), w.x(), w.y()});
    rooms.push_back(w.room());
  }
  std::vector<world::GraphEdgeSpec> edges;
  edges.reserve(static_cast<size_t>(request.graph().edges_size()));
  for (const v1::Edge& e : request.graph().edges()) {
    edges.push_back(
        {e.from(), e.to(), e.has_length() ? std::optional<double>(e.length()) : std::nullopt});
  }
  absl::StatusOr<PlanningGraph> graph =
      MakePlanningGraph(std::move(nodes), edges, std::move(rooms), config);
  if (!graph.ok()) return graph.status();

  PlanQuery query;
  query.start_waypoint_id = request.start_waypoint_id();
  for (const v1::ScoredObject& o : request.objects()) {
    query.objects.push_back({o.label(), o.waypoint_id(), o.probability()});
  }
  query.objective = request.objective().empty() ? kDefaultObjective : request.objective();
  query.solver = request.solver().empty() ? "auto" : request.solver();
  const v1::PlanParams& params = request.params();
  if (params.has_score_weight()) query.params.score_weight = params.score_weight();
  if (params.has_stop_mass()) query.params.stop_mass = params.stop_mass();
  query.params.time_budget_ms = params.time_budget_ms();
  if (params.seed() != 0) query.params.seed = params.seed();
  if (params.has_walk_speed_mps()) query.params.walk_speed_mps = params.walk_speed_mps();
  if (params.has_scan_seconds_per_stop())
    query.params.scan_seconds_per_stop = params.scan_seconds_per_stop();
  if (params.has_scan_seconds_per_object())
    query.params.scan_seconds_per_object = params.scan_seconds_per_object();
  if (params.has_miss_rate()) query.params.miss_rate = params.miss_rate();
  for (const v1::RoomProbability& room : request.rooms()) {
    query.rooms.push_back({room.name(), room.probability()});
  }
  for (const v1::WaypointSimilarity& s : request.similarity()) {
    query.similarity.emplace_back(s.waypoint_id(), s.similarity());
  }
  return PlanningInput{*std::move(graph), std::move(query)};
}

void ToProto(const Plan& plan, v1::PlanSearchResponse* response) {
  for (const PlannedStop& stop : plan.stops) {
    v1::PlannedStop* out = response->add_stops();
    out->set_waypoint_id(stop.waypoint_id);
    out->set_score(stop.score);
    out->set_cumulative_probability(stop.cumulative_probability);
    out->set_leg_distance(stop.leg_distance);
    out->set_cumulative_distance(stop.cumulative_distance);
    for (const std::string& id : stop.route) out->add_route(id);
    for (const std::string& label : stop.labels) out->add_labels(label);
  }
  response->set_cost(plan.cost);
  response->set_expected_distance(plan.expected_distance);
  response->set_expected_seconds(plan.expected_seconds);
  response->set_give_up_index(plan.give_up_index);
  response->set_solver_used(plan.solver_used);
  response->set_optimal(plan.optimal);
  response->set_solve_seconds(plan.solve_seconds);
  for (const std::string& id : plan.unreachable_waypoint_ids) {
    response->add_unreachable_waypoint_ids(id);
  }
  response->set_objective(plan.objective);
}

grpc::Status PlanningServiceImpl::PlanSearch(grpc::ServerContext* context,
                                             const v1::PlanSearchRequest* request,
                                             v1::PlanSearchResponse* response) {
  if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
  absl::StatusOr<PlanningInput> input = FromProto(*request, planner_.config());
  if (!input.ok()) return runtime::ToGrpcStatus(input.status());
  // The heuristic must finish inside the caller's deadline, leaving time to answer.
  int& budget = input->query.params.time_budget_ms;
  budget = BudgetWithinDeadlineMs(budget, planner_.config().solver.time_budget_ms,
                                  context->deadline(), std::chrono::system_clock::now());

  absl::StatusOr<Plan> plan = planner_.PlanSearch(input->graph, input->query);
  if (!plan.ok()) return runtime::ToGrpcStatus(plan.status());
  ToProto(*plan, response);
  log::Debug("planned", {{"objective", plan->objective},
                         {"solver", plan->solver_used},
                         {"stops", static_cast<int>(plan->stops.size())},
                         {"seconds", plan->solve_seconds}});
  return grpc::Status::OK;
}

}  // namespace losae::planning
