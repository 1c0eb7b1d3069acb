#include "services/fleet/core/fleet_explore.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/logging/log.h"
#include "services/fleet/core/fleet_split.h"

namespace losae::fleet {
namespace {

// A first split, and one more for each time robots failed with waypoints left.
constexpr int kMaxRounds = 4;

struct PartOutcome {
  absl::Status status;
  std::set<std::string> swept;
  double walked = 0;
  int objects = 0;
  v1::ExplorationState state = v1::EXPLORATION_STATE_UNSPECIFIED;
  std::string message;
};

}  // namespace

absl::Status ExploreWithFleet(const std::vector<FleetMember>& robots,
                              const v1::ExploreRequest& request, const search::TimeModel& time,
                              const std::function<void(const v1::ExploreEvent&)>& on_event) {
  std::mutex emit_mu;
  const auto emit = [&](v1::ExploreEvent event) {
    std::lock_guard<std::mutex> lock(emit_mu);
    on_event(event);
  };
  std::optional<v1::GetFarmResponse> farm;
  std::vector<std::string> unanswered;
  for (const FleetMember& robot : robots) {
    absl::StatusOr<v1::GetFarmResponse> got = robot.orchestrator->GetFarm();
    if (got.ok()) {
      farm = *std::move(got);
      break;
    }
    unanswered.push_back(absl::StrCat(robot.name, ": ", got.status().message()));
  }
  if (!farm.has_value()) {
    return absl::UnavailableError(absl::StrCat("no robot's orchestrator gave the farm's map (",
                                               absl::StrJoin(unanswered, "; "), ")"));
  }
  absl::StatusOr<world::WaypointGraph> graph = GraphOf(farm->map());
  if (!graph.ok()) return graph.status();
  std::vector<std::string> left;
  for (const std::string& w : request.waypoint_ids()) {
    if (!graph->IndexOf(w).has_value())
      return absl::InvalidArgumentError(absl::StrCat("waypoint_ids: \"", w, "\" is not on the farm's map"));
    left.push_back(w);
  }
  if (left.empty()) {
    for (int i = 0; i < graph->size(); ++i) left.push_back(graph->id(i));
  }
  std::map<size_t, std::string> dropped;
  double walked = 0;
  // Each robot's objects_so_far counts the one shared memory: its newest is the fleet's.
  int remembered = 0;
  absl::Status last_failure;
  for (int round = 1; round <= kMaxRounds && !left.empty(); ++round) {
    std::vector<size_t> asked;
    std::vector<RobotOrchestrator*> orchestrators;
    for (size_t r = 0; r < robots.size(); ++r) {
      if (dropped.count(r)) continue;
      asked.push_back(r);
      orchestrators.push_back(robots[r].orchestrator);
    }
    const auto answers = AskStatus(orchestrators, /*connect=*/true);
    SplitInput input;
    input.graph = &*graph;
    input.waypoints = left;
    input.pace = DefaultPace(time);
    input.remembered_in_every_share = false;  // an exploration plans no belief
    std::vector<size_t> fit;
    std::vector<const v1::GetRobotStatusResponse*> fit_answers;
    for (size_t i = 0; i < asked.size(); ++i) {
      const std::string why = answers[i].ok() ? UnfitToSearch(*answers[i], *graph)
                                              : std::string(answers[i].status().message());
      if (!why.empty()) {
        dropped[asked[i]] = why;
        continue;
      }
      fit.push_back(asked[i]);
      fit_answers.push_back(&*answers[i]);
      input.robots.push_back({robots[asked[i]].name, answers[i]->waypoint_id(), std::nullopt});
    }
    if (fit.empty()) {
      std::vector<std::string> why;
      for (const auto& [r, reason] : dropped) why.push_back(absl::StrCat(robots[r].name, ": ", reason));
      return absl::FailedPreconditionError(
          absl::StrCat("no robot of the fleet can explore (", absl::StrJoin(why, "; "), ")"));
    }
    const std::vector<std::optional<RobotPace>> paces = PacesOf(fit_answers);
    for (size_t i = 0; i < paces.size(); ++i) input.robots[i].pace = paces[i];
    absl::StatusOr<Split> split = SplitSearch(input);
    if (!split.ok()) return split.status();
    std::vector<std::string> described;
    for (const Share& share : split->shares) {
      if (!share.waypoints.empty())
        described.push_back(absl::StrFormat("%s %d waypoints", share.robot, share.waypoints.size()));
    }
    {
      v1::ExploreEvent event;
      event.set_state(v1::EXPLORATION_STATE_RUNNING);
      event.set_message(absl::StrCat(round == 1 ? "split between " : "split again between ",
                                     absl::StrJoin(described, ", ")));
      emit(event);
    }
    std::vector<PartOutcome> outcomes(fit.size());
    std::vector<std::thread> parts;
    for (size_t i = 0; i < fit.size(); ++i) {
      if (split->shares[i].waypoints.empty()) continue;
      parts.emplace_back([&, i] {
        const FleetMember& robot = robots[fit[i]];
        v1::ExploreRequest part = request;
        part.clear_waypoint_ids();
        for (const std::string& w : split->shares[i].waypoints) part.add_waypoint_ids(w);
        StreamAbort abort;
        PartOutcome& out = outcomes[i];
        out.status = robot.orchestrator->Explore(
            part,
            [&](const v1::ExploreEvent& e) {
              if (!e.waypoint_id().empty()) out.swept.insert(e.waypoint_id());
              out.walked = e.distance_walked();
              out.objects = e.objects_so_far();
              out.state = e.state();
              out.message = e.message();
              v1::ExploreEvent tagged = e;
              tagged.set_robot(robot.name);
              emit(tagged);
            },
            &abort);
      });
    }
    for (std::thread& t : parts) t.join();
    std::set<std::string> still(left.begin(), left.end());
    for (size_t i = 0; i < fit.size(); ++i) {
      const PartOutcome& out = outcomes[i];
      walked += out.walked;
      remembered = std::max(remembered, out.objects);
      if (split->shares[i].waypoints.empty()) continue;
      const bool done = out.status.ok() && out.state == v1::EXPLORATION_STATE_DONE;
      if (done) {
        // Its whole share: swept, or left out as fresh (stale_after).
        for (const std::string& w : split->shares[i].waypoints) still.erase(w);
        continue;
      }
      for (const std::string& w : out.swept) still.erase(w);
      const std::string why = out.status.ok() ? absl::StrCat("its exploration ended ", v1::ExplorationState_Name(out.state), ": ", out.message)
                                              : std::string(out.status.message());
      dropped[fit[i]] = why;
      last_failure = absl::UnavailableError(absl::StrCat(robots[fit[i]].name, ": ", why));
      log::Warning("a robot dropped out of the fleet's exploration",
                   {{"robot", robots[fit[i]].name}, {"reason", why}});
    }
    left.assign(still.begin(), still.end());
  }
  v1::ExploreEvent last;
  last.set_distance_walked(walked);
  last.set_objects_so_far(remembered);
  if (!left.empty()) {
    last.set_state(v1::EXPLORATION_STATE_FAILED);
    last.set_message(absl::StrCat(left.size(), " waypoints left unexplored: ", absl::StrJoin(left, ", ")));
    emit(last);
    return last_failure.ok() ? absl::UnavailableError(last.message()) : last_failure;
  }
  last.set_state(v1::EXPLORATION_STATE_DONE);
  last.set_done(true);
  last.set_message(absl::StrFormat("explored with %d robots: %.1f m walked, %d objects remembered",
                                   static_cast<int>(robots.size() - dropped.size()), walked,
                                   remembered));
  emit(last);
  return absl::OkStatus();
}

}  // namespace losae::fleet
