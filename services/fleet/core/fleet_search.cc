#include "services/fleet/core/fleet_search.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/logging/log.h"
#include "common/search/belief.h"
#include "common/search/calibration.h"
#include "services/fleet/core/fleet_split.h"
#include "services/orchestrator/core/proto_time.h"
#include "services/orchestrator/core/service_requests.h"

namespace losae::fleet {
namespace {

bool Terminal(v1::EpisodeState state) {
  return state == v1::EPISODE_STATE_SUCCEEDED || state == v1::EPISODE_STATE_NOT_FOUND ||
         state == v1::EPISODE_STATE_FAILED || state == v1::EPISODE_STATE_CANCELLED;
}

}  // namespace

absl::StatusOr<world::WaypointGraph> GraphOf(const v1::WaypointGraph& map) {
  std::vector<world::GraphNodeSpec> nodes;
  for (const v1::Waypoint& w : map.waypoints()) nodes.push_back({w.id(), w.x(), w.y()});
  std::vector<world::GraphEdgeSpec> edges;
  for (const v1::Edge& e : map.edges()) {
    world::GraphEdgeSpec edge{e.from(), e.to(), std::nullopt};
    if (e.has_length()) edge.length = e.length();
    edges.push_back(std::move(edge));
  }
  return world::WaypointGraph::Create(std::move(nodes), edges);
}

std::vector<std::optional<RobotPace>> PacesOf(
    const std::vector<const v1::GetRobotStatusResponse*>& statuses) {
  std::vector<std::optional<RobotPace>> paces(statuses.size());
  std::vector<bool> learned(statuses.size(), false);
  RobotPace sum;
  sum.time = {0, 0, 0, 0, 0};
  int learned_count = 0;
  for (size_t i = 0; i < statuses.size(); ++i) {
    if (statuses[i] == nullptr || !statuses[i]->has_time_model()) continue;
    const v1::TimeModel& model = statuses[i]->time_model();
    RobotPace pace;
    pace.time.walk_speed_mps = model.walk_speed_mps();
    pace.time.scan_seconds_per_stop = model.scan_seconds_per_stop();
    pace.time.scan_seconds_per_object = model.scan_seconds_per_object();
    pace.time.find_seconds = model.find_seconds();
    pace.look_around_seconds = statuses[i]->look_around_seconds();
    if (!pace.Validate().ok()) continue;  // the defaults price it
    paces[i] = pace;
    if (model.walks() > 0 || model.scans() > 0) {
      learned[i] = true;
      ++learned_count;
      sum.time.walk_speed_mps += pace.time.walk_speed_mps;
      sum.time.scan_seconds_per_stop += pace.time.scan_seconds_per_stop;
      sum.time.scan_seconds_per_object += pace.time.scan_seconds_per_object;
      sum.time.find_seconds += pace.time.find_seconds;
      sum.look_around_seconds += pace.look_around_seconds;
    }
  }
  if (learned_count == 0) return paces;
  const double n = learned_count;
  RobotPace mean;
  mean.time.walk_speed_mps = sum.time.walk_speed_mps / n;
  mean.time.scan_seconds_per_stop = sum.time.scan_seconds_per_stop / n;
  mean.time.scan_seconds_per_object = sum.time.scan_seconds_per_object / n;
  mean.time.find_seconds = sum.time.find_seconds / n;
  mean.look_around_seconds = sum.look_around_seconds / n;
  for (size_t i = 0; i < paces.size(); ++i) {
    if (!learned[i]) paces[i] = mean;
  }
  return paces;
}

std::string UnfitToSearch(const v1::GetRobotStatusResponse& status, const world::WaypointGraph& graph) {
  if (!status.error().empty()) return status.error();
  if (!status.connected()) return "not connected";
  const std::string& level = status.estop().stop_level();
  if (!level.empty() && level != "NONE" && level != "STOP_LEVEL_NONE")
    return absl::StrCat("estopped (", level, ")");
  if (!status.lease_problem().empty()) return status.lease_problem();
  if (!graph.IndexOf(status.waypoint_id()).has_value())
    return absl::StrCat("not localized on the farm's map (at \"", status.waypoint_id(), "\")");
  return "";
}

std::vector<absl::StatusOr<v1::GetRobotStatusResponse>> AskStatus(
    const std::vector<RobotOrchestrator*>& robots, bool connect) {
  std::vector<absl::StatusOr<v1::GetRobotStatusResponse>> answers(robots.size(),
                                                                  absl::UnknownError("not asked"));
  std::vector<std::thread> askers;
  for (size_t i = 0; i < robots.size(); ++i) {
    askers.emplace_back([&robots, &answers, connect, i] { answers[i] = robots[i]->RobotStatus(connect); });
  }
  for (std::thread& t : askers) t.join();
  return answers;
}

bool FoundState(v1::EpisodeState state) {
  return state == v1::EPISODE_STATE_APPROACHING || state == v1::EPISODE_STATE_GRASPING ||
         state == v1::EPISODE_STATE_RETURNING || state == v1::EPISODE_STATE_SUCCEEDED;
}

absl::Status FleetSearchConfig::Validate() const {
  if (absl::Status s = time.Validate(); !s.ok()) return s;
  if (max_rounds < 1) return absl::InvalidArgumentError("max_rounds must be at least 1");
  if (resplit_min_waypoints < 1)
    return absl::InvalidArgumentError("resplit_min_waypoints must be at least 1");
  return absl::OkStatus();
}

FleetSearch::FleetSearch(std::vector<FleetMember> robots, orchestrator::ReasoningClient* reasoning,
                         FleetSearchConfig config, std::function<void(const v1::Episode&)> publish)
    : robots_(std::move(robots)),
      reasoning_(reasoning),
      config_(std::move(config)),
      publish_(std::move(publish)) {}

FleetSearch::~FleetSearch() {
  for (std::unique_ptr<Part>& part : parts_) {
    if (part->thread.joinable()) part->thread.join();
  }
}

void FleetSearch::PublishLocked() {
  if (publish_) publish_(episode_);
}

void FleetSearch::Emit(v1::EpisodeState state, const std::string& message) {
  std::lock_guard<std::mutex> lock(mu_);
  v1::EpisodeEvent* event = episode_.add_events();
  event->set_episode_id(episode_.id());
  event->set_state(state);
  event->set_message(message);
  *event->mutable_time() = orchestrator::NowTimestamp();
  event->set_distance_walked(episode_.distance_walked());
  event->set_sequence(episode_.events_size());
  if (!FoundState(episode_.state()) || Terminal(state)) episode_.set_state(state);
  PublishLocked();
}

v1::Episode FleetSearch::Finish(v1::EpisodeState state, v1::EndReason reason,
                                const std::string& message, const std::string& failure) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    episode_.set_end_reason(reason);
    if (!failure.empty()) episode_.set_failure_reason(failure);
    *episode_.mutable_finished() = orchestrator::NowTimestamp();
    episode_.clear_unsearched_waypoint_ids();
    if (!episode_.found()) {
      for (const std::string& w : Unsearched()) episode_.add_unsearched_waypoint_ids(w);
    }
  }
  Emit(state, message);
  log::Info("fleet episode finished", {{"episode", episode_.id()},
                                       {"state", v1::EpisodeState_Name(state)},
                                       {"robot", episode_.robot()}});
  std::lock_guard<std::mutex> lock(mu_);
  return episode_;
}

std::vector<std::string> FleetSearch::Unsearched() const {
  std::vector<std::string> left;
  for (const std::string& w : coverage_) {
    if (!searched_.count(w)) left.push_back(w);
  }
  return left;
}

absl::StatusOr<FleetSearch::Belief> FleetSearch::Reason(v1::GetFarmResponse* farm) {
  std::vector<std::string> unanswered;
  bool answered = false;
  for (const FleetMember& robot : robots_) {
    absl::StatusOr<v1::GetFarmResponse> got = robot.orchestrator->GetFarm();
    if (got.ok()) {
      *farm = *std::move(got);
      answered = true;
      break;
    }
    unanswered.push_back(absl::StrCat(robot.name, ": ", got.status().message()));
  }
  if (!answered) {
    return absl::UnavailableError(absl::StrCat("no robot's orchestrator gave the farm's memory (",
                                               absl::StrJoin(unanswered, "; "), ")"));
  }
  std::vector<search::Remembered> remembered;
  for (const v1::SeenObject& o : farm->objects()) {
    if (o.state() != v1::OBJECT_STATE_GONE) remembered.push_back({o.label(), o.waypoint_id()});
  }
  if (remembered.empty())
    return absl::FailedPreconditionError("the fleet's memory is empty: explore first");
  const std::string target = episode_.request().target_label();
  Emit(v1::EPISODE_STATE_REASONING,
       absl::StrCat("asking where a ", target, " would be, among ", remembered.size(),
                    " remembered objects of the fleet's memory"));
  std::map<std::string, double> by_label;
  absl::StatusOr<v1::ScoreObjectsResponse> scores =
      reasoning_->ScoreObjects(orchestrator::ScoreObjectsRequestFor(target, remembered));
  if (scores.ok()) {
    for (const v1::ScoredObject& s : scores->scores()) by_label[s.label()] = s.probability();
  } else {
    std::lock_guard<std::mutex> lock(mu_);
    episode_.set_degraded(true);
    episode_.set_degraded_reason(absl::StrCat("reasoning unavailable (", scores.status().message(),
                                              "); the split weighs every object alike"));
    const std::vector<std::string> labels = search::DistinctLabels(remembered);
    for (const std::string& l : labels) by_label[l] = 1.0 / static_cast<double>(labels.size());
  }
  // The orchestrators' global calibration (each plans its share with its farm's own, once
  // learned): the split weighs places as the searches will.
  const std::vector<search::Candidate> candidates = search::Calibrate(
      search::ShareByInstance(remembered, by_label), search::DevelopmentCalibration());
  Belief belief{search::WaypointShares(candidates), search::ObjectsAt(remembered)};
  std::lock_guard<std::mutex> lock(mu_);
  episode_.clear_distribution();
  for (const search::Candidate& c : candidates) {
    v1::ScoredObject* scored = episode_.add_distribution();
    scored->set_label(c.label);
    scored->set_waypoint_id(c.waypoint_id);
    scored->set_probability(c.probability);
  }
  return belief;
}

std::vector<size_t> FleetSearch::Standing(const world::WaypointGraph& graph) {
  std::vector<size_t> asked;
  std::vector<RobotOrchestrator*> orchestrators;
  for (size_t r = 0; r < robots_.size(); ++r) {
    if (dropped_.count(r)) continue;
    asked.push_back(r);
    orchestrators.push_back(robots_[r].orchestrator);
  }
  const std::vector<absl::StatusOr<v1::GetRobotStatusResponse>> answers =
      AskStatus(orchestrators, /*connect=*/true);
  std::vector<size_t> fit;
  std::vector<const v1::GetRobotStatusResponse*> fit_answers;
  std::lock_guard<std::mutex> lock(mu_);
  for (size_t i = 0; i < asked.size(); ++i) {
    const size_t r = asked[i];
    const std::string why = answers[i].ok() ? UnfitToSearch(*answers[i], graph)
                                            : std::string(answers[i].status().message());
    if (why.empty()) {
      standing_[r] = answers[i]->waypoint_id();
      fit.push_back(r);
      fit_answers.push_back(&*answers[i]);
    } else {
      dropped_[r] = why;
      log::Warning("a robot cannot take part in the fleet's search",
                   {{"episode", episode_.id()}, {"robot", robots_[r].name}, {"reason", why}});
    }
  }
  const std::vector<std::optional<RobotPace>> paces = PacesOf(fit_answers);
  for (size_t i = 0; i < fit.size(); ++i) pace_[fit[i]] = paces[i];
  return fit;
}

void FleetSearch::Launch(const std::vector<std::pair<size_t, std::vector<std::string>>>& shares,
                         int round) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [robot, share] : shares) {
    auto part = std::make_unique<Part>();
    part->robot = robot;
    part->share = share;
    part->index = episode_.parts_size();
    v1::EpisodePart* record = episode_.add_parts();
    record->set_robot(robots_[robot].name);
    record->set_round(round);
    for (const std::string& w : share) record->add_waypoint_ids(w);
    parts_.push_back(std::move(part));
  }
  for (std::unique_ptr<Part>& part : parts_) {
    Part* p = part.get();
    p->thread = std::thread([this, p] { RunPart(p); });
  }
}

void FleetSearch::RunPart(Part* part) {
  v1::FindObjectRequest request;
  {
    std::lock_guard<std::mutex> lock(mu_);
    request = episode_.request();
  }
  request.clear_waypoint_ids();
  for (const std::string& w : part->share) request.add_waypoint_ids(w);
  RobotOrchestrator& orchestrator = *robots_[part->robot].orchestrator;
  const absl::Status stream = orchestrator.FindObject(
      request, [this, part](const v1::EpisodeEvent& event) { OnPartEvent(part, event); },
      &part->abort);
  std::string id;
  {
    std::lock_guard<std::mutex> lock(mu_);
    id = part->episode_id;
  }
  std::optional<v1::Episode> record;
  if (!id.empty()) {
    absl::StatusOr<v1::Episode> got = orchestrator.GetEpisode(id);
    if (got.ok() && Terminal(got->state())) record = *std::move(got);
  }
  std::lock_guard<std::mutex> lock(mu_);
  part->stream = stream;
  if (record.has_value()) {
    part->state = record->state();
    part->stops.assign(record->stops().begin(), record->stops().end());
    part->found = part->found || record->found();
    part->record = std::move(record);
  }
  part->done = true;
  changed_.notify_all();
}

void FleetSearch::OnPartEvent(Part* part, v1::EpisodeEvent event) {
  std::lock_guard<std::mutex> lock(mu_);
  v1::EpisodePart* record = episode_.mutable_parts(part->index);
  if (part->episode_id.empty()) {
    part->episode_id = event.episode_id();
    record->set_episode_id(event.episode_id());
  }
  // Live events (the walk's progress) are not kept by the orchestrators either.
  if (event.live()) return;
  part->state = event.state();
  record->set_state(event.state());
  record->set_distance_walked(event.distance_walked());
  if (!event.failure_reason().empty()) record->set_failure_reason(event.failure_reason());
  if (event.has_stop() && !event.stop().skipped() && !event.stop().waypoint_id().empty()) {
    part->stops.push_back(event.stop());
    part->second_look_at.clear();
    if (event.stop().found()) part->found = true;
  }
  // A second look begins with the walk back to the place (a find's walk-up and the walk home
  // name a searched place too, in their own states).
  if (event.state() == v1::EPISODE_STATE_NAVIGATING && !event.current_waypoint_id().empty()) {
    const bool searched = std::any_of(
        part->stops.begin(), part->stops.end(),
        [&](const v1::StopResult& stop) { return stop.waypoint_id() == event.current_waypoint_id(); });
    part->second_look_at = searched ? event.current_waypoint_id() : "";
  }
  if (FoundState(event.state())) part->found = true;
  double walked = 0;
  for (const v1::EpisodePart& p : episode_.parts()) walked += p.distance_walked();
  episode_.set_distance_walked(walked);
  // A robot's own end is not the fleet's: the fleet ends when its search does.
  if (!Terminal(event.state()) && (!FoundState(episode_.state()) || FoundState(event.state())))
    episode_.set_state(event.state());
  event.set_robot(robots_[part->robot].name);
  event.set_episode_id(episode_.id());
  event.set_distance_walked(walked);
  event.set_sequence(episode_.events_size() + 1);
  *episode_.add_events() = std::move(event);
  PublishLocked();
  changed_.notify_all();
}

void FleetSearch::CancelParts(const std::vector<Part*>& parts) {
  for (Part* part : parts) {
    std::string id;
    {
      std::lock_guard<std::mutex> lock(mu_);
      id = part->episode_id;
    }
    // Cancelled on the robot, the episode ends and its stream with it; an orchestrator that
    // does not answer has its stream cut.
    if (id.empty() || !robots_[part->robot].orchestrator->CancelEpisode(id).ok())
      part->abort.Abort();
  }
}

void FleetSearch::Supervise() {
  std::unique_lock<std::mutex> lock(mu_);
  bool resplitting = false;
  for (;;) {
    std::vector<Part*> running;
    const Part* finder = nullptr;
    bool left_early = false;  // a part done without a find, or worth calling away
    int left_by_running = 0;
    // The likeliest place a running robot has yet to search, for each robot.
    std::vector<double> likeliest_unsearched(parts_.size(), 0.0);
    for (size_t i = 0; i < parts_.size(); ++i) {
      Part* part = parts_[i].get();
      if (part->found && finder == nullptr) finder = part;
      if (!part->done) {
        running.push_back(part);
        const std::set<std::string> share = part->LeftOfShare();
        left_by_running += static_cast<int>(share.size());
        for (const std::string& w : share) {
          auto p = probability_.find(w);
          if (p != probability_.end())
            likeliest_unsearched[i] = std::max(likeliest_unsearched[i], p->second);
        }
        // Each place of its share searched once, the robot goes on with second looks at them:
        // the first look at a place another robot has yet to reach is worth more.
        if (share.empty() && !part->share.empty()) left_early = true;
      } else if (!part->found) {
        // Done with its share, or dropped out with some of it unsearched.
        left_early = true;
        if (part->state != v1::EPISODE_STATE_NOT_FOUND || !part->stream.ok())
          left_by_running += static_cast<int>(part->LeftOfShare().size());
      }
    }
    if (running.empty()) return;
    // A robot going back for a second look while places of its share are left (an orchestrator
    // takes it before the places where nothing is remembered, its own share its only measure):
    // the first look at another robot's place is worth more when the target is likelier there
    // than at the second look's place with the first look there having missed it.
    for (size_t i = 0; i < parts_.size() && !left_early; ++i) {
      const Part& part = *parts_[i];
      if (part.done || part.second_look_at.empty()) continue;
      auto p = probability_.find(part.second_look_at);
      const double second_look = config_.time.miss_rate * (p == probability_.end() ? 0.0 : p->second);
      for (size_t j = 0; j < parts_.size(); ++j) {
        if (j != i && likeliest_unsearched[j] > second_look) left_early = true;
      }
    }
    const bool resplit = finder == nullptr && !cancelled_ &&
                         (resplitting || (left_early && left_by_running >= config_.resplit_min_waypoints));
    if (resplit && !resplitting) {
      resplitting = true;
      log::Info("fleet search splits again",
                {{"episode", episode_.id()}, {"waypoints_left", left_by_running}});
    }
    std::vector<Part*> to_cancel;
    for (Part* part : running) {
      if (part->cancel_sent) continue;
      if (cancelled_ || (finder != nullptr && part != finder)) {
        to_cancel.push_back(part);
      } else if (resplit && part->state != v1::EPISODE_STATE_SCANNING) {
        // A robot amid a stop's looks is called away once they end: a find among them (a look
        // again from closer) is the search's, and a stop cut short would be searched by nobody.
        to_cancel.push_back(part);
      }
    }
    if (!to_cancel.empty()) {
      for (Part* part : to_cancel) part->cancel_sent = true;
      lock.unlock();
      CancelParts(to_cancel);
      lock.lock();
      continue;
    }
    changed_.wait_for(lock, std::chrono::milliseconds(200));
  }
}

std::optional<std::pair<size_t, std::optional<v1::Episode>>> FleetSearch::CloseRound() {
  for (std::unique_ptr<Part>& part : parts_) {
    if (part->thread.joinable()) part->thread.join();
  }
  std::lock_guard<std::mutex> lock(mu_);
  std::optional<std::pair<size_t, std::optional<v1::Episode>>> finder;
  for (std::unique_ptr<Part>& part : parts_) {
    v1::EpisodePart* record = episode_.mutable_parts(part->index);
    record->set_state(part->state);
    if (part->record.has_value()) {
      record->set_distance_walked(part->record->distance_walked());
      if (!part->record->failure_reason().empty())
        record->set_failure_reason(part->record->failure_reason());
    }
    std::set<std::string> visited;
    for (const v1::StopResult& stop : part->stops) {
      searched_.insert(stop.waypoint_id());
      visited.insert(stop.waypoint_id());
      *episode_.add_stops() = stop;
    }
    for (const std::string& w : visited) ++visits_[w];
    const std::string& name = robots_[part->robot].name;
    if (part->found) {
      if (!finder.has_value()) finder.emplace(part->robot, part->record);
      continue;
    }
    if (!part->stream.ok()) {
      dropped_[part->robot] = std::string(part->stream.message());
      record->set_failure_reason(dropped_[part->robot]);
    } else if (part->state == v1::EPISODE_STATE_NOT_FOUND) {
      // Its coverage is complete: what it did not search it could not reach.
      settled_.insert(part->share.begin(), part->share.end());
    } else if (part->state == v1::EPISODE_STATE_FAILED) {
      dropped_[part->robot] = record->failure_reason().empty() ? "its episode failed"
                                                               : record->failure_reason();
    } else if (part->state == v1::EPISODE_STATE_CANCELLED && !part->cancel_sent) {
      dropped_[part->robot] = "its episode was cancelled on the robot";
    }
    if (dropped_.count(part->robot)) {
      log::Warning("a robot dropped out of the fleet's search",
                   {{"episode", episode_.id()}, {"robot", name}, {"reason", dropped_[part->robot]}});
    }
  }
  double walked = 0;
  for (const v1::EpisodePart& p : episode_.parts()) walked += p.distance_walked();
  episode_.set_distance_walked(walked);
  parts_.clear();
  PublishLocked();
  return finder;
}

bool FleetSearch::SentAwayFromItsFind(
    const std::pair<size_t, std::optional<v1::Episode>>& finder) {
  const std::optional<v1::Episode>& record = finder.second;
  std::lock_guard<std::mutex> lock(mu_);
  return !cancelled_ && record.has_value() && record->state() == v1::EPISODE_STATE_CANCELLED &&
         !record->found_waypoint_id().empty();
}

v1::Episode FleetSearch::FinishFound(size_t robot, const std::optional<v1::Episode>& record) {
  const std::string& name = robots_[robot].name;
  {
    std::lock_guard<std::mutex> lock(mu_);
    episode_.set_robot(name);
    episode_.set_found(true);
    if (record.has_value()) {
      episode_.set_found_waypoint_id(record->found_waypoint_id());
      *episode_.mutable_found_position() = record->found_position();
      episode_.set_grasped(record->grasped());
      episode_.set_released(record->released());
      episode_.set_found_image(record->found_image());
      episode_.set_found_context_image(record->found_context_image());
      episode_.set_grasp_image(record->grasp_image());
      episode_.set_unconfirmed_finds(record->unconfirmed_finds());
    }
  }
  if (!record.has_value()) {
    return Finish(v1::EPISODE_STATE_FAILED, v1::END_REASON_FAILED,
                  absl::StrCat(name, " saw the ", episode_.request().target_label(),
                               ", then its orchestrator stopped answering"),
                  "the finder's orchestrator stopped answering");
  }
  if (record->state() == v1::EPISODE_STATE_SUCCEEDED) {
    return Finish(v1::EPISODE_STATE_SUCCEEDED, v1::END_REASON_FOUND,
                  absl::StrCat(name, " found the ", episode_.request().target_label(), " at ",
                               record->found_waypoint_id()));
  }
  return Finish(record->state(), record->end_reason(),
                absl::StrCat(name, " saw the ", episode_.request().target_label(), " at ",
                             record->found_waypoint_id(), ", then: ", record->failure_reason()),
                record->failure_reason());
}

v1::Episode FleetSearch::Run(v1::Episode episode) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    episode_ = std::move(episode);
    episode_.set_state(v1::EPISODE_STATE_REASONING);
  }
  v1::GetFarmResponse farm;
  absl::StatusOr<Belief> belief = Reason(&farm);
  if (!belief.ok()) {
    const std::string why(belief.status().message());
    return Finish(v1::EPISODE_STATE_FAILED, v1::END_REASON_FAILED, why, why);
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    probability_ = belief->by_waypoint;
  }
  absl::StatusOr<world::WaypointGraph> graph = GraphOf(farm.map());
  if (!graph.ok()) {
    const std::string why = absl::StrCat("the farm's map: ", graph.status().message());
    return Finish(v1::EPISODE_STATE_FAILED, v1::END_REASON_FAILED, why, why);
  }
  const v1::FindObjectRequest& request = episode_.request();
  if (request.waypoint_ids_size() > 0) {
    for (const std::string& w : request.waypoint_ids()) {
      if (!graph->IndexOf(w).has_value()) {
        const std::string why = absl::StrCat("waypoint_ids: \"", w, "\" is not on the farm's map");
        return Finish(v1::EPISODE_STATE_FAILED, v1::END_REASON_FAILED, why, why);
      }
      coverage_.push_back(w);
    }
  } else {
    for (int i = 0; i < graph->size(); ++i) {
      if (request.coverage() != v1::COVERAGE_REMEMBERED_PLACES || belief->objects.count(graph->id(i)))
        coverage_.push_back(graph->id(i));
    }
  }
  for (int round = 1; round <= config_.max_rounds; ++round) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (cancelled_) break;
    }
    // First the places nobody has searched; once there are none, a second look at those whose
    // robot was called away from its share (to search elsewhere, or by a drop-out) before it
    // could take the second looks it would have (a robot's own search does: side views where
    // the waypoint's looks may have missed).
    int fewest = 2;
    for (const std::string& w : coverage_) {
      if (!settled_.count(w)) fewest = std::min(fewest, visits_[w]);
    }
    std::vector<std::string> left;
    for (const std::string& w : coverage_) {
      if (!settled_.count(w) && fewest < 2 && visits_[w] == fewest) left.push_back(w);
    }
    if (left.empty()) {
      return Finish(v1::EPISODE_STATE_NOT_FOUND, v1::END_REASON_COVERAGE_COMPLETE,
                    absl::StrCat("not found: the fleet searched every place (",
                                 coverage_.size(), " waypoints)"));
    }
    const std::vector<size_t> fit = Standing(*graph);
    if (fit.empty()) {
      std::vector<std::string> why;
      for (const auto& [r, reason] : dropped_) why.push_back(absl::StrCat(robots_[r].name, ": ", reason));
      const std::string message =
          absl::StrCat("no robot of the fleet can search (", absl::StrJoin(why, "; "), ")");
      return Finish(v1::EPISODE_STATE_FAILED, v1::END_REASON_FAILED, message, message);
    }
    SplitInput input;
    input.graph = &*graph;
    input.waypoints = left;
    input.probability = belief->by_waypoint;
    input.objects = belief->objects;
    input.pace = DefaultPace(config_.time);
    for (size_t r : fit) input.robots.push_back({robots_[r].name, standing_[r], pace_[r]});
    absl::StatusOr<Split> split = SplitSearch(input);
    if (!split.ok()) {
      const std::string why = absl::StrCat("splitting the search: ", split.status().message());
      return Finish(v1::EPISODE_STATE_FAILED, v1::END_REASON_FAILED, why, why);
    }
    std::vector<std::pair<size_t, std::vector<std::string>>> shares;
    std::vector<std::string> described;
    std::set<std::string> given;
    for (size_t i = 0; i < fit.size(); ++i) {
      const Share& share = split->shares[i];
      if (share.waypoints.empty()) continue;
      shares.emplace_back(fit[i], share.waypoints);
      given.insert(share.waypoints.begin(), share.waypoints.end());
      described.push_back(absl::StrFormat("%s %d places from %s", share.robot,
                                          share.waypoints.size(), standing_[fit[i]]));
    }
    // What no robot can reach from where they stand is out of the search (and stays unsearched),
    // so that it does not hold back the second look at the rest.
    for (const std::string& w : left) {
      if (!given.count(w)) settled_.insert(w);
    }
    if (shares.empty()) {
      return Finish(v1::EPISODE_STATE_NOT_FOUND, v1::END_REASON_COVERAGE_COMPLETE,
                    absl::StrCat("not found: no robot can reach the ", left.size(),
                                 " places left"));
    }
    Emit(v1::EPISODE_STATE_PLANNING,
         absl::StrFormat("%s%s %d robots: %s; expected to find it in %.0f s",
                         fewest > 0 ? "a second look at the places searched once, " : "",
                         round == 1 ? "split between" : "split again between", shares.size(),
                         absl::StrJoin(described, ", "), split->expected_seconds));
    Launch(shares, round);
    Supervise();
    auto finder = CloseRound();
    // The fleet's cancel can cross a find on the wire: the robot ends the step it is in (its
    // looks at a stop), sees the target, then stops, CANCELLED. The find is the search's: that
    // robot is sent back to it (it looks again and walks up to it) instead of the fleet ending
    // CANCELLED with the target seen.
    while (finder.has_value() && round < config_.max_rounds && SentAwayFromItsFind(*finder)) {
      const std::string& found_at = finder->second->found_waypoint_id();
      ++round;
      Emit(v1::EPISODE_STATE_PLANNING,
           absl::StrCat(robots_[finder->first].name, " saw the ", request.target_label(), " at ",
                        found_at, " as the search split again: back to it"));
      Launch({{finder->first, {found_at}}}, round);
      Supervise();
      finder = CloseRound();
    }
    if (finder.has_value()) return FinishFound(finder->first, finder->second);
  }
  bool cancelled;
  {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled = cancelled_;
  }
  if (cancelled) return Finish(v1::EPISODE_STATE_CANCELLED, v1::END_REASON_CANCELLED, "cancelled");
  return Finish(v1::EPISODE_STATE_NOT_FOUND, v1::END_REASON_STOP_LIMIT,
                absl::StrCat("not found after ", config_.max_rounds, " splits of the search"));
}

void FleetSearch::Cancel() {
  std::lock_guard<std::mutex> lock(mu_);
  cancelled_ = true;
  changed_.notify_all();
}

std::map<std::string, std::string> FleetSearch::RunningParts() {
  std::lock_guard<std::mutex> lock(mu_);
  std::map<std::string, std::string> running;
  for (const std::unique_ptr<Part>& part : parts_) {
    if (!part->done) running[robots_[part->robot].name] = part->episode_id;
  }
  return running;
}

}  // namespace losae::fleet
