// The other services' side of the search session: reasoning's ScoreObjects request for the
// remembered objects, a (re-)plan as a PlanSearchRequest under the episode's time model, Room
// Search's inputs asked of reasoning once, and the plan's stops as the search policy reads them.
// Conversion only: the rules are common/search's.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_SERVICE_REQUESTS_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_SERVICE_REQUESTS_H_

#include <map>
#include <string>
#include <vector>

#include "common/search/belief.h"
#include "common/search/search_policy.h"
#include "common/search/time_left.h"
#include "losae/v1/planning.pb.h"
#include "losae/v1/reasoning.pb.h"
#include "services/orchestrator/core/clients.h"

namespace losae::orchestrator {

// p(target | label) for each distinct label, with the labels remembered together at a waypoint as
// places (a place with a purpose: a workshop), at most 1000.
v1::ScoreObjectsRequest ScoreObjectsRequestFor(const std::string& target,
                                               const std::vector<search::Remembered>& objects);

struct PlanSettings {
  std::string objective;
  std::string solver = "auto";
  search::TimeModel time;
  int budget_ms = 0;
};

// The request for a plan of every stop from `input` (the policy applies the give-up rule).
v1::PlanSearchRequest PlanRequestFor(const v1::WaypointGraph& graph, const search::PlanInput& input,
                                     const PlanSettings& settings);

// The plan's stops with the objective's belief in each.
std::vector<search::OrderedStop> StopsOf(const v1::PlanSearchResponse& plan);

// Room Search's inputs: reasoning's p(target in room) and each waypoint's best similarity. With
// reasoning unavailable, what it gave (possibly nothing) and `degraded` set.
struct RoomSearchInputs {
  v1::PlanSearchRequest inputs;  // rooms and similarity only
  bool degraded = false;
};
RoomSearchInputs AskRoomSearchInputs(ReasoningClient& reasoning, const std::string& target,
                                     const std::map<std::string, std::vector<std::string>>& rooms,
                                     const std::vector<search::Remembered>& objects);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_SERVICE_REQUESTS_H_
