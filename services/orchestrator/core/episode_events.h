// The episode's event records, built in one place: each event's header (state, message, time,
// progress, distance, stop), the live map it carries for the tablet (pose, current stop, route
// and stops ahead, objects looked at, seconds left), and the texts of the search's outcomes.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_EVENTS_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_EVENTS_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/search/search_policy.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/object_memory.h"
#include "services/orchestrator/core/robot_session.h"

namespace losae::orchestrator {

// Where the episode is, for the counters of every event.
struct EventCounters {
  double progress = 0;
  double walked_m = 0;
  int stop_index = 0;
  int stop_count = 0;
};

// What the tablet's map shows: the stop walked to or searched (the start on the way back);
// whether it is still to be searched; what is left of the walk to it; the objects looked at there.
struct MapView {
  std::string current;
  bool current_unsearched = false;
  std::vector<std::string> route_ahead;
  std::optional<double> walk_left_m;
  double walk_length_m = 0;
  std::vector<const MemoryObject*> looking_at;
};

// A new event of `episode` (not added to it).
v1::EpisodeEvent NewEvent(const v1::Episode& episode, v1::EpisodeState state,
                          const std::string& message, const EventCounters& counters);

void SetPose(const spot::Pose2& pose, v1::Pose2D* out);

// The event's live map data. `ahead` is the stops the search will still visit (nullptr before
// the first plan or once the target is found); `seconds_left` is the ETA.
void AddMapData(const RobotSession& robot, const MapView& view,
                const std::vector<search::StopAhead>* ahead, const search::SecondsLeft& seconds_left,
                v1::EpisodeEvent* event);

// "expected_time plan from w1: 3 stops (w1 → w2 → w3), 12.0 m in all, about 40 s to find".
std::string PlanMessage(const std::string& method, const std::string& start,
                        const v1::PlanSearchResponse& plan);

// "most likely near: hammer 0.60, bucket 0.30, hose 0.10" and what else weighed in.
std::string MostLikelyMessage(const std::map<std::string, double>& by_label,
                              const std::string& found_prior_note, bool degraded);

// Why a search that did not find the target ended.
struct SearchEnd {
  search::Ending ending = search::Ending::kExhausted;
  double progress = 0;   // the belief's share searched
  double stop_mass = 0;  // the give-up rule's
  int max_stops = 0;
  int stops = 0;    // visited
  int skipped = 0;  // of them, not reached
  std::vector<std::string> unsearched;  // the places never searched
  std::string budget;                   // how the budget was spent
};
std::string NotFoundMessage(const SearchEnd& end);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_EVENTS_H_
