#include "common/search/offline_episode.h"

#include <algorithm>
#include <optional>
#include <random>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/hashing/fnv1a.h"
#include "common/search/distance_oracle.h"
#include "common/search/look_plan.h"
#include "common/search/outcome.h"

namespace losae::search {
namespace {

// The offline detector: the target is seen when the robot searches its waypoint, unless it misses.
bool SeesTarget(const Visit& visit, const world::Trial& trial, double miss_rate,
                std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  return visit.waypoint_id == trial.target_waypoint && !(unit(rng) < miss_rate);
}

// Room Search's inputs: p(target in room) and each waypoint's best similarity.
absl::Status AddRoomSearchInputs(const world::World& world, const world::Trial& trial,
                                 const std::vector<Remembered>& objects, Reasoner& reasoner,
                                 OfflinePlanSetup* setup) {
  std::vector<std::string> names;
  for (const auto& [room, members] : world::RoomMembership(world)) names.push_back(room);
  absl::StatusOr<std::map<std::string, double>> room_p = reasoner.score_rooms(trial.target, names, {});
  if (!room_p.ok()) return room_p.status();
  absl::StatusOr<std::map<std::string, double>> similar =
      reasoner.similarity(trial.target, DistinctLabels(objects), {});
  if (!similar.ok()) return similar.status();
  setup->rooms = *std::move(room_p);
  setup->similarity = BestSimilarityByWaypoint(objects, *similar);
  return absl::OkStatus();
}

// The world's objects where they stand, with the belief's probability of each (the candidates
// are one per object, in order; an oracle's extra one stands for nothing remembered).
std::map<std::string, std::vector<StopObject>> StopObjectsOf(const world::World& world,
                                            const std::vector<Candidate>& candidates,
                                            const LookGeometry& looks) {
  std::map<std::string, geometry::Vec3> waypoints;
  for (const world::Waypoint& w : world.waypoints) waypoints[w.id] = {w.x, w.y, 0};
  std::vector<PlacedCandidate> placed;
  for (size_t i = 0; i < world.objects.size() && i < candidates.size(); ++i) {
    const world::Object& o = world.objects[i];
    placed.push_back({o.label, o.waypoint, {o.x, o.y, o.z}, candidates[i].probability});
  }
  return StopObjects(looks, waypoints, placed);
}

}  // namespace

absl::StatusOr<OfflineEpisode> RunOfflineEpisode(const world::World& world, int trial,
                                                 const std::string& start,
                                                 const MethodTraits& method,
                                                 const std::string& label, Reasoner& reasoner,
                                                 const OfflineOptions& options,
                                                 OfflinePlannerFactory& planners) {
  const world::Trial& t = world.trials[static_cast<size_t>(trial)];
  std::vector<Remembered> objects;
  for (const world::Object& o : world.objects) objects.push_back({o.label, o.waypoint});
  absl::StatusOr<std::map<std::string, double>> p =
      reasoner.score_objects(t.target, DistinctLabels(objects), world::LabelsByWaypoint(world));
  if (!p.ok()) return p.status();

  absl::StatusOr<world::WaypointGraph> graph = world::BuildGraph(world);
  if (!graph.ok()) return graph.status();
  const std::optional<int> from = graph->IndexOf(start), goal = graph->IndexOf(t.target_waypoint);
  if (!from || !goal) {
    return absl::InvalidArgumentError(
        absl::StrCat("trial ", trial, ": unknown start or target waypoint"));
  }
  OfflineEpisode result;
  result.shortest_m = graph->From(*from).distance[static_cast<size_t>(*goal)];

  SearchSpec spec = options.spec;
  spec.replan = method.replan;
  spec.revisit_searched = planners.WeighsStopsByProbability(method.objective);
  OfflinePlanSetup setup;
  setup.objective = method.objective;
  setup.time = spec.time;
  setup.plan_budget_ms = options.plan_budget_ms;
  setup.exact_max_stops = options.exact_max_stops;
  if (method.objective == "room_search") {
    if (absl::Status s = AddRoomSearchInputs(world, t, objects, reasoner, &setup); !s.ok()) return s;
  }
  absl::StatusOr<std::unique_ptr<StopPlanner>> planner = planners.Make(world, setup);
  if (!planner.ok()) return planner.status();

  const std::map<std::string, int> objects_at = ObjectsAt(objects);
  const DistanceOracle distances(&*graph);
  std::vector<Candidate> candidates =
      BuildBelief(method.belief, objects, *p, t.target, t.target_waypoint);
  if (method.belief == BeliefSource::kReasoning) {
    result.raw_belief = candidates;
    candidates = Calibrate(candidates, options.calibration);
  }
  result.belief = WaypointShares(candidates);
  std::map<std::string, std::vector<StopObject>> stop_objects =
      StopObjectsOf(world, candidates, spec.looks);
  SearchPolicy policy(spec.Policy(), std::move(candidates), planner->get());
  const SearchCosts costs =
      spec.Costs(distances.AsFunction(), objects_at, std::move(stop_objects));
  policy.set_costs(costs);
  std::vector<std::string> waypoints;
  for (const world::Waypoint& w : world.waypoints) waypoints.push_back(w.id);
  policy.set_map_waypoints(std::move(waypoints));
  if (absl::Status begun = policy.Begin(start); !begun.ok()) {
    return absl::Status(begun.code(), absl::StrCat("trial ", trial, ": ", begun.message()));
  }
  for (const OrderedStop& stop : policy.plan()) result.first_plan.push_back(stop.waypoint_id);

  std::mt19937_64 miss_rng(hashing::SplitMix64(
      options.seed ^ hashing::Fnv1a(absl::StrCat(world.name, "/", trial, "/", start, "/", label))));
  std::string here = start;
  SearchEvidence evidence;
  for (;;) {
    absl::StatusOr<std::optional<Visit>> visit = policy.Next(here);
    if (!visit.ok()) return visit.status();
    if (!visit->has_value()) break;
    result.distance_m += distances.Distance(here, (*visit)->waypoint_id);
    here = (*visit)->waypoint_id;
    result.stops_visited = (*visit)->index;
    result.seconds += VisitSeconds(costs, **visit);
    evidence.Searched((*visit)->waypoint_id, /*some_views_lost=*/false);
    if (SeesTarget(**visit, t, options.miss_rate, miss_rng)) {
      result.found = true;
      break;
    }
    if (absl::Status s = policy.SearchedInVain(**visit); !s.ok()) return s;
  }
  if (!result.found) result.failed = !JudgeEnd(policy.ending(), evidence).not_found;
  const double walked = result.distance_m;
  result.seconds += walked / spec.time.walk_speed_mps;
  if (result.found) {
    result.pe = walked <= 1e-12 ? 1.0 : std::min(1.0, result.shortest_m / walked);
    result.spl = walked <= 1e-12 ? 1.0 : result.shortest_m / std::max(walked, result.shortest_m);
  }
  return result;
}

}  // namespace losae::search
