#include "services/orchestrator/core/service_requests.h"

#include <set>

namespace losae::orchestrator {

v1::ScoreObjectsRequest ScoreObjectsRequestFor(const std::string& target,
                                               const std::vector<search::Remembered>& objects) {
  v1::ScoreObjectsRequest request;
  request.set_target_label(target);
  for (const std::string& l : search::DistinctLabels(objects)) request.add_seen_labels(l);
  std::map<std::string, std::set<std::string>> labels_at;
  for (const search::Remembered& o : objects) labels_at[o.waypoint_id].insert(o.label);
  for (const auto& [waypoint, together] : labels_at) {
    // Reasoning takes at most 1000 places; a farm has far fewer waypoints.
    if (together.size() < 2 || request.places_size() >= 1000) continue;
    v1::LabelGroup* place = request.add_places();
    for (const std::string& l : together) place->add_labels(l);
  }
  return request;
}

v1::PlanSearchRequest PlanRequestFor(const v1::WaypointGraph& graph, const search::PlanInput& input,
                                     const PlanSettings& settings) {
  v1::PlanSearchRequest request;
  *request.mutable_graph() = graph;
  request.set_start_waypoint_id(input.start_waypoint_id);
  request.set_objective(settings.objective);
  request.set_solver(settings.solver.empty() ? "auto" : settings.solver);
  v1::PlanParams& params = *request.mutable_params();
  params.set_stop_mass(1.0);
  params.set_time_budget_ms(settings.budget_ms);
  params.set_miss_rate(settings.time.miss_rate);
  params.set_walk_speed_mps(settings.time.walk_speed_mps);
  params.set_scan_seconds_per_stop(settings.time.scan_seconds_per_stop);
  params.set_scan_seconds_per_object(settings.time.scan_seconds_per_object);
  for (const search::Candidate& c : input.objects) {
    v1::ScoredObject* o = request.add_objects();
    o->set_label(c.label);
    o->set_waypoint_id(c.waypoint_id);
    o->set_probability(c.probability);
  }
  return request;
}

std::vector<search::OrderedStop> StopsOf(const v1::PlanSearchResponse& plan) {
  std::vector<search::OrderedStop> stops;
  for (const v1::PlannedStop& s : plan.stops()) stops.push_back({s.waypoint_id(), s.score()});
  return stops;
}

RoomSearchInputs AskRoomSearchInputs(ReasoningClient& reasoning, const std::string& target,
                                     const std::map<std::string, std::vector<std::string>>& rooms,
                                     const std::vector<search::Remembered>& objects) {
  RoomSearchInputs out;
  v1::ScoreRoomsRequest room_request;
  room_request.set_target_label(target);
  for (const auto& [room, members] : rooms) room_request.add_room_names(room);
  absl::StatusOr<v1::ScoreRoomsResponse> room_scores = reasoning.ScoreRooms(room_request);
  v1::SimilarityRequest similarity;
  similarity.set_target_label(target);
  std::set<std::string> labels;
  for (const search::Remembered& o : objects) labels.insert(o.label);
  for (const std::string& l : labels) similarity.add_labels(l);
  absl::StatusOr<v1::SimilarityResponse> similar = reasoning.Similarity(similarity);
  out.degraded = !room_scores.ok() || !similar.ok();
  if (room_scores.ok()) {
    for (const v1::RoomScore& r : room_scores->scores()) {
      v1::RoomProbability* room = out.inputs.add_rooms();
      room->set_name(r.room());
      room->set_probability(r.probability());
    }
  }
  std::map<std::string, double> by_label;
  if (similar.ok()) {
    for (const v1::LabelSimilarity& s : similar->similarities()) by_label[s.label()] = s.similarity();
  }
  for (const auto& [w, s] : search::BestSimilarityByWaypoint(objects, by_label)) {
    v1::WaypointSimilarity* out_similarity = out.inputs.add_similarity();
    out_similarity->set_waypoint_id(w);
    out_similarity->set_similarity(s);
  }
  return out;
}

}  // namespace losae::orchestrator
