#include "services/planning/core/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "services/planning/core/objective.h"

namespace losae::planning {
namespace {

std::string Quoted(const std::string& text) { return absl::StrCat("\"", text, "\""); }

bool ValidProbability(double p) { return std::isfinite(p) && p >= 0; }

}  // namespace

absl::Status PlanParams::Validate() const {
  if (!(score_weight >= 0 && score_weight <= 1e6)) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.score_weight must be within 0..1e6, got ", score_weight));
  }
  if (!std::isfinite(stop_mass) || stop_mass <= 0 || stop_mass > 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.stop_mass must be within (0, 1], got ", stop_mass));
  }
  if (time_budget_ms < 0 || time_budget_ms > 60000) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.time_budget_ms must be within 0..60000, got ", time_budget_ms));
  }
  if (!std::isfinite(walk_speed_mps) || walk_speed_mps <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.walk_speed_mps must be finite and > 0, got ", walk_speed_mps));
  }
  if (!std::isfinite(scan_seconds_per_stop) || scan_seconds_per_stop < 0 ||
      !std::isfinite(scan_seconds_per_object) || scan_seconds_per_object < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.scan_seconds_per_stop and scan_seconds_per_object must be finite "
                     "and >= 0, got ",
                     scan_seconds_per_stop, " and ", scan_seconds_per_object));
  }
  if (!std::isfinite(miss_rate) || miss_rate < 0 || miss_rate >= 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.miss_rate must be within [0, 1), got ", miss_rate));
  }
  return absl::OkStatus();
}

absl::Status PlannerConfig::Validate() const {
  if (max_waypoints < 1) return absl::InvalidArgumentError("max_waypoints must be positive");
  if (max_stops < 1) return absl::InvalidArgumentError("max_stops must be positive");
  if (!(max_dijkstra_work > 0)) return absl::InvalidArgumentError("max_dijkstra_work must be > 0");
  return solver.Validate();
}

absl::StatusOr<PlanningGraph> MakePlanningGraph(std::vector<world::GraphNodeSpec> waypoints,
                                                const std::vector<world::GraphEdgeSpec>& edges,
                                                std::vector<std::string> rooms,
                                                const PlannerConfig& config) {
  if (waypoints.size() > static_cast<size_t>(config.max_waypoints)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "graph has ", waypoints.size(), " waypoints; the limit is ", config.max_waypoints));
  }
  if (waypoints.empty()) return absl::InvalidArgumentError("graph has no waypoints");
  rooms.resize(waypoints.size());
  absl::StatusOr<world::WaypointGraph> graph =
      world::WaypointGraph::Create(std::move(waypoints), edges);
  if (!graph.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("graph.", graph.status().message()));
  }
  return PlanningGraph{*std::move(graph), std::move(rooms)};
}

absl::StatusOr<Plan> Planner::PlanSearch(const PlanningGraph& planning_graph,
                                         const PlanQuery& query) const {
  const auto started = std::chrono::steady_clock::now();
  const world::WaypointGraph& graph = planning_graph.graph;
  if (absl::Status status = query.params.Validate(); !status.ok()) return status;
  std::optional<int> start = graph.IndexOf(query.start_waypoint_id);
  if (!start.has_value()) {
    return absl::InvalidArgumentError(
        absl::StrCat("start_waypoint_id ", Quoted(query.start_waypoint_id), ": unknown waypoint"));
  }
  absl::StatusOr<std::unique_ptr<Objective>> objective =
      MakeObjective(query.objective, query.params);
  if (!objective.ok()) return objective.status();
  absl::StatusOr<std::unique_ptr<Solver>> solver = MakeSolver(query.solver);
  if (!solver.ok()) return solver.status();

  // eq. 2: s(w) = Σ p over the objects at w.
  std::vector<double> node_score(static_cast<size_t>(graph.size()), 0.0);
  for (size_t i = 0; i < query.objects.size(); ++i) {
    const ObjectScore& object = query.objects[i];
    const std::string where = absl::StrCat("objects[", i, "] (", Quoted(object.label), ")");
    std::optional<int> node = graph.IndexOf(object.waypoint_id);
    if (!node.has_value()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": unknown waypoint ", Quoted(object.waypoint_id)));
    }
    if (!ValidProbability(object.probability)) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, ": probability must be finite and non-negative, got ", object.probability));
    }
    node_score[static_cast<size_t>(*node)] += object.probability;
  }
  std::vector<int> stop_nodes;
  for (int node = 0; node < graph.size(); ++node) {
    if (node_score[static_cast<size_t>(node)] > 0) stop_nodes.push_back(node);
  }
  if (stop_nodes.empty()) {
    return absl::InvalidArgumentError(
        "all object probabilities are zero (or there are no objects): nothing to search");
  }
  if (!std::isfinite(std::accumulate(node_score.begin(), node_score.end(), 0.0))) {
    return absl::InvalidArgumentError("the sum of the object probabilities overflows");
  }
  if (stop_nodes.size() > static_cast<size_t>(config_.max_stops)) {
    return absl::InvalidArgumentError(absl::StrCat(
        stop_nodes.size(), " waypoints hold objects; the limit is ", config_.max_stops));
  }
  const double work = static_cast<double>(stop_nodes.size() + 1) *
                      static_cast<double>(graph.size() + graph.edge_count());
  if (work > config_.max_dijkstra_work) {
    return absl::InvalidArgumentError(
        absl::StrCat(stop_nodes.size(), " stops on a graph of ", graph.size(),
                     " waypoints is too large a problem for one request"));
  }
  // Ties are broken by waypoint id: stops are indexed in id order.
  std::sort(stop_nodes.begin(), stop_nodes.end(),
            [&](int a, int b) { return graph.id(a) < graph.id(b); });

  absl::flat_hash_map<std::string, double> similarity;
  for (size_t i = 0; i < query.similarity.size(); ++i) {
    const auto& [waypoint, value] = query.similarity[i];
    if (!graph.IndexOf(waypoint).has_value()) {
      return absl::InvalidArgumentError(
          absl::StrCat("similarity[", i, "]: unknown waypoint ", Quoted(waypoint)));
    }
    if (!std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrCat("similarity[", i, "]: must be finite"));
    }
    similarity[waypoint] = value;
  }
  for (size_t i = 0; i < query.rooms.size(); ++i) {
    const RoomProbability& room = query.rooms[i];
    const std::string where = absl::StrCat("rooms[", i, "] (", Quoted(room.name), ")");
    if (!ValidProbability(room.probability)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": probability must be finite and non-negative"));
    }
    if (std::find(planning_graph.room_of.begin(), planning_graph.room_of.end(), room.name) ==
            planning_graph.room_of.end() ||
        room.name.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": no waypoint is in this room"));
    }
  }

  world::ShortestPaths from_start = graph.From(*start);
  Plan plan;
  plan.objective = std::string((*objective)->name());
  std::vector<int> reachable;
  for (int node : stop_nodes) {
    if (from_start.Reachable(node)) {
      reachable.push_back(node);
    } else {
      plan.unreachable_waypoint_ids.push_back(graph.id(node));
    }
  }
  if (reachable.empty()) {
    plan.solver_used = "none";
    plan.solve_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return plan;
  }
  // The target can only be found where the robot can go: normalise over the reachable stops.
  double total = 0;
  for (int node : reachable) total += node_score[static_cast<size_t>(node)];

  const int n = static_cast<int>(reachable.size());
  Instance instance;
  instance.n = n;
  std::vector<StopInfo> stops(static_cast<size_t>(n));
  std::map<int, int> stop_of_node;
  for (int s = 0; s < n; ++s) {
    const int node = reachable[static_cast<size_t>(s)];
    stop_of_node[node] = s;
    instance.score.push_back(node_score[static_cast<size_t>(node)] / total);
    instance.start_distance.push_back(from_start.distance[static_cast<size_t>(node)]);
    StopInfo& info = stops[static_cast<size_t>(s)];
    info.waypoint_id = graph.id(node);
    info.node = node;
    info.room = planning_graph.room_of[static_cast<size_t>(node)];
    auto it = similarity.find(info.waypoint_id);
    info.similarity = it == similarity.end() ? 0.0 : it->second;
  }
  for (const ObjectScore& object : query.objects) {
    if (object.probability <= 0) continue;
    auto it = stop_of_node.find(*graph.IndexOf(object.waypoint_id));
    if (it == stop_of_node.end()) continue;
    stops[static_cast<size_t>(it->second)].objects.push_back(
        {object.probability / total, object.label});
  }
  std::vector<int> objects_at(static_cast<size_t>(n), 0);
  for (const ObjectScore& object : query.objects) {
    auto it = stop_of_node.find(*graph.IndexOf(object.waypoint_id));
    if (it != stop_of_node.end()) ++objects_at[static_cast<size_t>(it->second)];
  }
  std::vector<double> scan_seconds;
  for (int objects : objects_at) scan_seconds.push_back(query.params.ScanSeconds(objects));
  std::vector<world::ShortestPaths> from_stop;
  from_stop.reserve(static_cast<size_t>(n));
  for (int node : reachable) from_stop.push_back(graph.From(node));
  instance.dist.assign(static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      instance.dist[static_cast<size_t>(a * n + b)] =
          from_stop[static_cast<size_t>(a)]
              .distance[static_cast<size_t>(reachable[static_cast<size_t>(b)])];
    }
  }

  SolverOptions solver_options = config_.solver;
  if (query.params.time_budget_ms > 0) solver_options.time_budget_ms = query.params.time_budget_ms;
  solver_options.seed = query.params.seed;
  OrderContext context{instance,   stops,     query,    graph,          planning_graph.room_of,
                       from_start, from_stop, **solver, solver_options, scan_seconds};
  absl::StatusOr<Ordering> ordering = (*objective)->Order(context);
  if (!ordering.ok()) return ordering.status();
  plan.solver_used = ordering->solver_used;
  plan.optimal = ordering->optimal;

  plan.cost = EvaluateOrder(instance, LosaeObjective(query.params.score_weight), ordering->order);
  plan.expected_distance = EvaluateOrder(instance, ExpectedDistanceObjective(), ordering->order);
  plan.expected_seconds =
      EvaluateOrder(TimedInstance(instance, scan_seconds, query.params.walk_speed_mps),
                    ExpectedTimeObjective(query.params.miss_rate), ordering->order);
  double cumulative_probability = 0;
  double cumulative_distance = 0;
  const world::ShortestPaths* previous = &from_start;
  for (int s : ordering->order) {
    const StopInfo& info = stops[static_cast<size_t>(s)];
    PlannedStop stop;
    stop.waypoint_id = info.waypoint_id;
    stop.score = ordering->belief.empty() ? instance.score[static_cast<size_t>(s)]
                                          : ordering->belief[static_cast<size_t>(s)];
    cumulative_probability += stop.score;
    stop.cumulative_probability = std::min(1.0, cumulative_probability);
    stop.leg_distance = previous->distance[static_cast<size_t>(info.node)];
    cumulative_distance += stop.leg_distance;
    stop.cumulative_distance = cumulative_distance;
    stop.route = graph.RouteIds(previous->RouteTo(info.node));
    std::vector<std::pair<double, std::string>> objects = info.objects;
    std::stable_sort(objects.begin(), objects.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& object : objects) {
      if (std::find(stop.labels.begin(), stop.labels.end(), object.second) == stop.labels.end()) {
        stop.labels.push_back(object.second);
      }
    }
    if (plan.give_up_index < 0 && cumulative_probability >= query.params.stop_mass - 1e-9) {
      plan.give_up_index = static_cast<int>(plan.stops.size());
    }
    plan.stops.push_back(std::move(stop));
    previous = &from_stop[static_cast<size_t>(s)];
  }
  if (plan.give_up_index < 0) plan.give_up_index = static_cast<int>(plan.stops.size()) - 1;
  plan.solve_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return plan;
}

int BudgetWithinDeadlineMs(int requested_ms, int default_ms,
                           std::chrono::system_clock::time_point deadline,
                           std::chrono::system_clock::time_point now) {
  const int asked = requested_ms == 0 ? default_ms : requested_ms;
  if (asked < 0) return asked;
  if (deadline <= now) return 1;
  // In 64-bit milliseconds, compared before narrowing: a far deadline leaves more than any budget
  // (time_point::max() is about 9e15 ms away; 8 times that still fits).
  const int64_t left =
      std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
  return static_cast<int>(std::min<int64_t>(asked, std::max<int64_t>(1, left * 8 / 10)));
}

}  // namespace losae::planning
