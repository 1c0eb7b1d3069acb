// The search policy's planner in this process (the offline evaluator's; the orchestrator asks the
// planning service instead): each PlanInput becomes a PlanQuery on one graph.
#ifndef LOSAE_SERVICES_PLANNING_CORE_STOP_PLANNER_H_
#define LOSAE_SERVICES_PLANNING_CORE_STOP_PLANNER_H_

#include <memory>
#include <string>
#include <vector>

#include "common/search/offline_episode.h"
#include "common/search/search_policy.h"
#include "common/world/world.h"
#include "services/planning/core/planner.h"

namespace losae::planning {

class InProcessStopPlanner final : public search::StopPlanner {
 public:
  // `base` carries the objective, solver, params and Room Search's inputs; its start and objects
  // come from each PlanInput. `planner` and `graph` are not owned.
  InProcessStopPlanner(const Planner* planner, const PlanningGraph* graph, PlanQuery base)
      : planner_(planner), graph_(graph), base_(std::move(base)) {}

  absl::StatusOr<std::vector<search::OrderedStop>> Plan(const search::PlanInput& input) override;

 private:
  const Planner* planner_;
  const PlanningGraph* graph_;
  PlanQuery base_;
};

// The planners of offline episodes: one planner in process per episode on the world's graph,
// reproducible on a loaded machine (only the work budget ends the heuristic).
class InProcessPlannerFactory final : public search::OfflinePlannerFactory {
 public:
  absl::StatusOr<std::unique_ptr<search::StopPlanner>> Make(
      const world::World& world, const search::OfflinePlanSetup& setup) override;
  bool WeighsStopsByProbability(const std::string& objective) const override;
};

// planning's PlanParams with the search's time model.
void ApplyTimeModel(const search::TimeModel& time, PlanParams* params);

}  // namespace losae::planning

#endif  // LOSAE_SERVICES_PLANNING_CORE_STOP_PLANNER_H_
