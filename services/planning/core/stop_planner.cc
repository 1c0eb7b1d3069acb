#include "services/planning/core/stop_planner.h"

#include <map>
#include <utility>

namespace losae::planning {
namespace {

// A planner, its graph and the stop planner over them, owned together for one episode.
class OwningStopPlanner final : public search::StopPlanner {
 public:
  OwningStopPlanner(PlannerConfig config, PlanningGraph graph, PlanQuery base)
      : planner_(std::move(config)), graph_(std::move(graph)),
        stops_(&planner_, &graph_, std::move(base)) {}
  absl::StatusOr<std::vector<search::OrderedStop>> Plan(const search::PlanInput& input) override {
    return stops_.Plan(input);
  }

 private:
  const Planner planner_;
  const PlanningGraph graph_;
  InProcessStopPlanner stops_;
};

}  // namespace

void ApplyTimeModel(const search::TimeModel& time, PlanParams* params) {
  params->walk_speed_mps = time.walk_speed_mps;
  params->scan_seconds_per_stop = time.scan_seconds_per_stop;
  params->scan_seconds_per_object = time.scan_seconds_per_object;
  params->miss_rate = time.miss_rate;
}

bool InProcessPlannerFactory::WeighsStopsByProbability(const std::string& objective) const {
  return planning::WeighsStopsByProbability(objective);
}

absl::StatusOr<std::unique_ptr<search::StopPlanner>> InProcessPlannerFactory::Make(
    const world::World& world, const search::OfflinePlanSetup& setup) {
  std::vector<world::GraphNodeSpec> nodes;
  std::vector<world::GraphEdgeSpec> edges;
  std::map<std::string, std::string> room_of;
  for (const auto& [room, members] : world::RoomMembership(world)) {
    for (const std::string& w : members) room_of[w] = room;
  }
  std::vector<std::string> rooms;
  for (const world::Waypoint& w : world.waypoints) {
    nodes.push_back({w.id, w.x, w.y});
    rooms.push_back(room_of.count(w.id) ? room_of[w.id] : "");
  }
  for (const world::Edge& e : world.edges) edges.push_back({e.from, e.to, e.length});
  PlannerConfig config;
  // Exact above 16 stops costs seconds per plan (2^n states); hundreds of episodes want the
  // heuristic.
  config.solver.exact_max_stops = setup.exact_max_stops;
  config.solver.stop_at_deadline = false;
  absl::StatusOr<PlanningGraph> graph = MakePlanningGraph(nodes, edges, rooms, config);
  if (!graph.ok()) return graph.status();
  PlanQuery query;
  query.objective = setup.objective;
  query.params.time_budget_ms = setup.plan_budget_ms;
  ApplyTimeModel(setup.time, &query.params);
  for (const auto& [room, p] : setup.rooms) query.rooms.push_back({room, p});
  for (const auto& [waypoint, s] : setup.similarity) query.similarity.push_back({waypoint, s});
  return std::make_unique<OwningStopPlanner>(std::move(config), *std::move(graph),
                                             std::move(query));
}

absl::StatusOr<std::vector<search::OrderedStop>> InProcessStopPlanner::Plan(
    const search::PlanInput& input) {
  PlanQuery query = base_;
  query.start_waypoint_id = input.start_waypoint_id;
  query.objects.clear();
  for (const search::Candidate& c : input.objects)
    query.objects.push_back({c.label, c.waypoint_id, c.probability});
  // The planner orders every stop; the policy applies the give-up rule as stops are searched.
  query.params.stop_mass = 1.0;
  absl::StatusOr<planning::Plan> plan = planner_->PlanSearch(*graph_, query);
  if (!plan.ok()) return plan.status();
  std::vector<search::OrderedStop> stops;
  for (const PlannedStop& stop : plan->stops) stops.push_back({stop.waypoint_id, stop.score});
  return stops;
}

}  // namespace losae::planning
