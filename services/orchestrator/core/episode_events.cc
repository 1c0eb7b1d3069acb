#include "services/orchestrator/core/episode_events.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "services/orchestrator/core/episode_store.h"
#include "services/orchestrator/core/proto_time.h"

namespace losae::orchestrator {

v1::EpisodeEvent NewEvent(const v1::Episode& episode, v1::EpisodeState state,
                          const std::string& message, const EventCounters& counters) {
  v1::EpisodeEvent event;
  event.set_episode_id(episode.id());
  event.set_state(state);
  event.set_message(message);
  *event.mutable_time() = NowTimestamp();
  event.set_progress(std::min(1.0, counters.progress));
  event.set_distance_walked(counters.walked_m);
  event.set_stop_index(counters.stop_index);
  event.set_stop_count(counters.stop_count);
  return event;
}

void SetPose(const spot::Pose2& pose, v1::Pose2D* out) {
  out->set_x(pose.x);
  out->set_y(pose.y);
  out->set_yaw(pose.yaw);
}

void AddMapData(const RobotSession& robot, const MapView& view,
                const std::vector<search::StopAhead>* ahead, const search::SecondsLeft& seconds_left,
                v1::EpisodeEvent* event) {
  if (std::optional<spot::Pose2> pose = robot.LastPose()) SetPose(*pose, event->mutable_robot_pose());
  const auto waypoint = [&](const std::string& id, v1::Waypoint* out) {
    out->set_id(id);
    if (std::optional<int> node = robot.graph().IndexOf(id)) {
      out->set_x(robot.graph().x(*node));
      out->set_y(robot.graph().y(*node));
      // The map's waypoints in the graph's order (RobotSession::LoadMap): the room, for a line
      // such as "going to the wash station".
      const v1::WaypointGraph& map = robot.graph_proto();
      if (*node < map.waypoints_size() && map.waypoints(*node).id() == id)
        out->set_room(map.waypoints(*node).room());
    }
  };
  event->set_current_waypoint_id(view.current);
  for (const std::string& id : view.route_ahead) waypoint(id, event->add_route_ahead());
  if (IsTerminal(event->state())) {
    event->set_seconds_left(0);
    event->set_seconds_left_p90(0);
    event->set_seconds_left_expected_error(0);
    return;
  }
  if (ahead != nullptr) {
    for (size_t i = 0; i < ahead->size(); ++i) {
      // The current stop is shown as such, not as one ahead (a later visit of it, for side
      // views, is).
      const std::string& id = (*ahead)[i].waypoint_id;
      if (i == 0 && id == view.current && view.current_unsearched) continue;
      waypoint(id, event->add_stops_ahead());
    }
  }
  for (const MemoryObject* object : view.looking_at) {
    v1::LookedAtObject* out = event->add_looking_at();
    if (object->id > 0) out->set_object_id(absl::StrCat("o", object->id));
    out->set_label(object->label);
    out->mutable_position()->set_x(object->position.x);
    out->mutable_position()->set_y(object->position.y);
    out->mutable_position()->set_z(object->position.z);
  }
  event->set_seconds_left(seconds_left.median);
  event->set_seconds_left_p90(seconds_left.p90);
  event->set_seconds_left_expected_error(seconds_left.expected_error);
}

std::string PlanMessage(const std::string& method, const std::string& start,
                        const v1::PlanSearchResponse& plan) {
  std::vector<std::string> route;
  for (const v1::PlannedStop& s : plan.stops()) route.push_back(s.waypoint_id());
  return absl::StrFormat(
      "%s plan from %s: %d stops (%s), %.1f m in all, about %.0f s to find", method, start,
      plan.stops_size(), absl::StrJoin(route, " → "),
      plan.stops_size() > 0 ? plan.stops(plan.stops_size() - 1).cumulative_distance() : 0.0,
      plan.expected_seconds());
}

std::string MostLikelyMessage(const std::map<std::string, double>& by_label,
                              const std::string& found_prior_note, bool degraded) {
  std::vector<std::pair<double, std::string>> top;
  for (const auto& [label, p] : by_label) top.push_back({p, label});
  std::sort(top.rbegin(), top.rend());
  std::vector<std::string> best;
  for (size_t i = 0; i < top.size() && i < 3; ++i)
    best.push_back(absl::StrFormat("%s %.2f", top[i].second, top[i].first));
  return absl::StrCat("most likely near: ", absl::StrJoin(best, ", "), found_prior_note,
                      degraded ? " [degraded]" : "");
}

std::string NotFoundMessage(const SearchEnd& end) {
  std::string left;
  if (!end.unsearched.empty()) {
    const size_t shown = std::min<size_t>(end.unsearched.size(), 8);
    left = absl::StrCat(
        "; never searched: ",
        absl::StrJoin(end.unsearched.begin(), end.unsearched.begin() + static_cast<long>(shown),
                      ", "),
        end.unsearched.size() > shown ? absl::StrCat(" and ", end.unsearched.size() - shown, " more")
                                      : "");
  }
  switch (end.ending) {
    case search::Ending::kGaveUp:
      return absl::StrFormat(
          "not found: the stops searched held %.0f%% of the probability (the request's stop_mass "
          "%.0f%%)%s",
          100 * end.progress, 100 * end.stop_mass, left);
    case search::Ending::kStopLimit:
      return absl::StrCat("not found: the search reached its limit of ", end.max_stops, " stops",
                          left);
    case search::Ending::kBudget:
      return absl::StrCat("not found: the budget is spent (", end.budget, ")", left);
    default:
      return end.skipped > 0
                 ? absl::StrCat("not found: every reachable place was searched (", end.stops,
                                " stops, ", end.skipped, " could not be reached)", left)
                 : absl::StrCat("not found: every place was searched (", end.stops, " stops)",
                                left);
  }
}

}  // namespace losae::orchestrator
