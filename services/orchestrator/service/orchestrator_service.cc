#include "services/orchestrator/service/orchestrator_service.h"

#include <algorithm>
#include <set>
#include <limits>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "common/logging/log.h"
#include "common/mapviz/map_picture.h"
#include "common/runtime/grpc_status.h"
#include "common/spot_client/robot_error.h"
#include "google/protobuf/util/time_util.h"
#include "common/search/look_plan.h"
#include "services/orchestrator/core/episode_listing.h"
#include "services/orchestrator/core/page_token.h"
#include "services/orchestrator/core/proto_time.h"
#include "services/orchestrator/core/target_resolution.h"
#include "services/orchestrator/service/find_request.h"
#include "services/planning/core/planner.h"
#include "services/reasoning/core/label_text.h"

namespace losae::orchestrator {
namespace {

using google::protobuf::util::TimeUtil;
using runtime::ToGrpcStatus;

prometheus::Histogram::BucketBoundaries DurationBuckets() {
  return {1, 5, 15, 30, 60, 120, 300, 600, 1800};
}
prometheus::Histogram::BucketBoundaries DistanceBuckets() {
  return {5, 10, 25, 50, 100, 200, 400, 800};
}

const char* StateLabel(v1::EpisodeState state) {
  switch (state) {
    case v1::EPISODE_STATE_SUCCEEDED:
      return "succeeded";
    case v1::EPISODE_STATE_NOT_FOUND:
      return "not_found";
    case v1::EPISODE_STATE_FAILED:
      return "failed";
    case v1::EPISODE_STATE_CANCELLED:
      return "cancelled";
    default:
      return "running";
  }
}

// The refusals a client acts on, with the details it acts by (proto/losae/v1/orchestrator.proto
// lists them per RPC): a tablet offers "watch it" from EPISODE_RUNNING's episode_id.
grpc::Status EpisodeRunningError(const std::string& episode_id, const std::string& target,
                                 const std::string& message) {
  return ToGrpcStatus(runtime::WithErrorInfo(absl::FailedPreconditionError(message),
                                             "EPISODE_RUNNING",
                                             {{"episode_id", episode_id}, {"target_label", target}}));
}

grpc::Status ExplorationRunningError(const std::string& exploration_id,
                                     const std::string& message) {
  return ToGrpcStatus(runtime::WithErrorInfo(absl::FailedPreconditionError(message),
                                             "EXPLORATION_RUNNING",
                                             {{"exploration_id", exploration_id}}));
}

// A library's INVALID_ARGUMENT about a request field, with a BadRequest naming that field.
absl::Status OfField(const absl::Status& status, absl::string_view field) {
  if (status.code() != absl::StatusCode::kInvalidArgument) return status;
  return runtime::WithFieldViolation(status, field, status.message());
}

// mapviz::CheckSize's refusals begin with the side they are about.
absl::Status OfPictureSize(const absl::Status& status) {
  return OfField(status, absl::StartsWith(status.message(), "height") ? "height" : "width");
}


}  // namespace

absl::Status OrchestratorConfig::Validate() const {
  if (absl::Status s = robot.Validate(); !s.ok()) return s;
  if (absl::Status s = explore.Validate(); !s.ok()) return s;
  if (absl::Status s = episode.Validate(); !s.ok()) return s;
  if (episode_deadline <= absl::ZeroDuration())
    return absl::InvalidArgumentError("episode_deadline must be positive");
  return absl::OkStatus();
}

OrchestratorServiceImpl::OrchestratorServiceImpl(OrchestratorDeps deps, OrchestratorConfig config,
                                                 prometheus::Registry& registry)
    : deps_(std::move(deps)),
      config_(std::move(config)),
      resolver_(deps_.reasoning.get(), deps_.perception.get()),
      episodes_(prometheus::BuildCounter()
                    .Name("losae_episodes_total")
                    .Help("FindObject episodes by method and outcome")
                    .Register(registry)),
      duration_(prometheus::BuildHistogram()
                    .Name("losae_episode_duration_seconds")
                    .Help("FindObject episode duration by method")
                    .Register(registry)),
      distance_(prometheus::BuildHistogram()
                    .Name("losae_episode_distance_meters")
                    .Help("Distance walked per FindObject episode by method")
                    .Register(registry)),
      stops_(prometheus::BuildHistogram()
                 .Name("losae_episode_stops")
                 .Help("Stops visited per episode")
                 .Register(registry)
                 .Add({}, prometheus::Histogram::BucketBoundaries{1, 2, 3, 5, 8, 13, 21, 34})),
      state_(prometheus::BuildGauge()
                 .Name("losae_episode_state")
                 .Help("1 for the state the current episode is in (idle when none runs)")
                 .Register(registry)) {
  for (int s = v1::EPISODE_STATE_REASONING; s <= v1::EPISODE_STATE_CANCELLED; ++s) {
    state_.Add({{"state", v1::EpisodeState_Name(static_cast<v1::EpisodeState>(s))}}).Set(0);
  }
  state_.Add({{"state", "IDLE"}}).Set(1);
  // Every method's series exist from the start, so dashboards and alerts read 0, not "no data".
  for (const std::string& method : MethodNames()) {
    for (v1::EpisodeState end : {v1::EPISODE_STATE_SUCCEEDED, v1::EPISODE_STATE_NOT_FOUND,
                                 v1::EPISODE_STATE_FAILED, v1::EPISODE_STATE_CANCELLED}) {
      episodes_.Add({{"method", method}, {"outcome", StateLabel(end)}});
    }
    duration_.Add({{"method", method}}, DurationBuckets());
    distance_.Add({{"method", method}}, DistanceBuckets());
  }
}

OrchestratorServiceImpl::~OrchestratorServiceImpl() {
  std::shared_ptr<Active> active = Current();
  if (active != nullptr) {
    active->cancel = true;
    if (active->thread.joinable()) active->thread.join();
  }
  std::shared_ptr<Exploration> exploration;
  {
    std::lock_guard<std::mutex> lock(mu_);
    exploration = exploration_;
  }
  if (exploration != nullptr) {
    exploration->cancel = true;
    if (exploration->thread.joinable()) exploration->thread.join();
  }
}

std::shared_ptr<OrchestratorServiceImpl::Active> OrchestratorServiceImpl::Current() {
  std::lock_guard<std::mutex> lock(mu_);
  return active_;
}

std::shared_ptr<OrchestratorServiceImpl::Active> OrchestratorServiceImpl::Running(
    const std::string& episode_id) {
  std::shared_ptr<Active> active = Current();
  if (active == nullptr) return nullptr;
  std::lock_guard<std::mutex> lock(active->mu);
  return active->snapshot.id() == episode_id ? active : nullptr;
}

grpc::Status OrchestratorServiceImpl::RobotBeingTaken() {
  // Taking the robot takes seconds (power, lease, the map): a retry after one is not a spin.
  return ToGrpcStatus(runtime::WithRetryInfo(
      runtime::WithErrorInfo(absl::FailedPreconditionError("the robot is being taken for another "
                                                           "request; try again when it has started"),
                             "ROBOT_BEING_TAKEN"),
      absl::Seconds(1)));
}

std::optional<OrchestratorServiceImpl::RunningEpisode> OrchestratorServiceImpl::StillRunning() {
  if (active_ == nullptr) return std::nullopt;
  // The episode's thread rewrites the snapshot under the episode's own lock: read it under that
  // lock too, or a refusal may name an episode half copied (an empty id).
  std::lock_guard<std::mutex> lock(active_->mu);
  if (active_->done) return std::nullopt;
  return RunningEpisode{active_->snapshot.id(), active_->snapshot.request().target_label()};
}

namespace {

// Why the robot could not be taken, with the code a client should act on.
absl::Status CannotTakeTheRobot(const absl::Status& cause) {
  const std::string message = absl::StrCat("cannot take the robot: ", cause.message());
  const std::optional<spot::RobotError> kind = spot::RobotErrorOf(cause);
  if (!kind.has_value() || *kind == spot::RobotError::kUnavailable ||
      *kind == spot::RobotError::kTimeout) {
    return absl::UnavailableError(message);  // the robot or the link: worth a retry
  }
  // Someone must act first (release the estop, hand the lease back, fix the credentials): a retry
  // by itself would meet the same refusal.
  absl::Status refused = absl::FailedPreconditionError(message);
  switch (*kind) {
    case spot::RobotError::kEstopped:
      return runtime::WithErrorInfo(refused, "ROBOT_ESTOPPED");
    case spot::RobotError::kLeaseLost: {
      std::map<std::string, std::string> holder;
      if (std::optional<std::string> who = spot::LeaseHolderOf(cause)) holder["holder"] = *who;
      return runtime::WithErrorInfo(refused, "LEASE_HELD_BY_ANOTHER_CLIENT", holder);
    }
    default:
      return runtime::WithErrorInfo(refused, absl::AsciiStrToUpper(absl::StrCat(
                                                 "ROBOT_", spot::RobotErrorName(*kind))));
  }
}

}  // namespace

absl::StatusOr<RobotSession*> OrchestratorServiceImpl::Robot() {
  // Called by the request that holds the robot's claim (ClaimRobot), without mu_: asking the robot
  // for its status or connecting it can take tens of seconds, and every reader needs mu_. A robot
  // that lost its lease or power (restarted, reset, taken over) since the last activity is taken
  // again from the start.
  if (robot_ != nullptr) {
    absl::StatusOr<spot::RobotStatus> status = robot_->Status();
    if (status.ok() && status->motors_on && status->lease_problem.empty()) return robot_.get();
    log::Warning("the robot changed hands since the last activity; taking it again",
                 {{"reason", status.ok() ? (status->motors_on ? status->lease_problem
                                                              : std::string("motors off"))
                                         : std::string(status.status().message())}});
    std::lock_guard<std::mutex> lock(robot_ptr_mu_);
    robot_.reset();
  }
  absl::StatusOr<std::unique_ptr<RobotSession>> session =
      RobotSession::Start(deps_.make_robot(), config_.robot);
  if (!session.ok()) return CannotTakeTheRobot(session.status());
  {
    std::lock_guard<std::mutex> lock(robot_ptr_mu_);
    robot_ = *std::move(session);
  }
  RememberMap(robot_->graph_proto());
  return robot_.get();
}

void OrchestratorServiceImpl::RememberMap(const v1::WaypointGraph& map) {
  {
    std::lock_guard<std::mutex> lock(map_mu_);
    map_ = map;
  }
  if (absl::Status s = deps_.store->SaveMap(map); !s.ok())
    log::Error("cannot save the robot's map", {{"error", s}});
}

absl::StatusOr<v1::WaypointGraph> OrchestratorServiceImpl::Map() {
  std::lock_guard<std::mutex> lock(map_mu_);
  if (!map_.has_value()) {
    absl::StatusOr<std::optional<v1::WaypointGraph>> stored = deps_.store->LoadMap();
    if (!stored.ok()) return stored.status();
    map_ = *std::move(stored);
  }
  if (!map_.has_value()) {
    return runtime::WithErrorInfo(
        absl::FailedPreconditionError("no map of the farm yet: the robot's map is read when it is "
                                      "first taken (explore or search first)"),
        "NO_MAP");
  }
  return *map_;
}

absl::StatusOr<std::vector<v1::SeenObject>> OrchestratorServiceImpl::RememberedObjects() {
  absl::StatusOr<std::vector<MemoryObject>> objects = deps_.memory->List();
  if (!objects.ok()) return objects.status();
  std::vector<v1::SeenObject> seen;
  for (const MemoryObject& o : *objects) seen.push_back(ToSeenObject(o));
  return seen;
}

void OrchestratorServiceImpl::Record(const v1::Episode& episode) {
  const std::string method =
      episode.request().method().empty() ? planning::kDefaultObjective : episode.request().method();
  episodes_.Add({{"method", method}, {"outcome", StateLabel(episode.state())}}).Increment();
  const double seconds = static_cast<double>(TimeUtil::DurationToMilliseconds(episode.finished() -
                                                                              episode.started())) /
                         1000;
  duration_.Add({{"method", method}}, DurationBuckets()).Observe(seconds);
  distance_.Add({{"method", method}}, DistanceBuckets()).Observe(episode.distance_walked());
  stops_.Observe(episode.stops_size());
}

void OrchestratorServiceImpl::Publish(const std::shared_ptr<Active>& active,
                                      const v1::Episode& episode) {
  if (absl::Status s = deps_.store->Save(episode); !s.ok()) {
    log::Error("cannot save the episode", {{"episode", episode.id()}, {"error", s}});
  }
  // One state at a time: an episode that ended leaves the robot idle (its outcome is counted in
  // losae_episodes_total), not in a terminal state beside IDLE.
  const bool over = IsTerminal(episode.state());
  for (int s = v1::EPISODE_STATE_REASONING; s <= v1::EPISODE_STATE_CANCELLED; ++s) {
    state_.Add({{"state", v1::EpisodeState_Name(static_cast<v1::EpisodeState>(s))}})
        .Set(!over && s == episode.state() ? 1 : 0);
  }
  state_.Add({{"state", "IDLE"}}).Set(over ? 1 : 0);
  std::lock_guard<std::mutex> lock(active->mu);
  active->snapshot = episode;
  active->done = IsTerminal(episode.state());
  active->changed.notify_all();
}

void OrchestratorServiceImpl::PublishLive(const std::shared_ptr<Active>& active,
                                          const v1::EpisodeEvent& event) {
  std::lock_guard<std::mutex> lock(active->mu);
  active->live = event;
  ++active->live_seq;
  active->live_after = active->snapshot.events_size();
  active->changed.notify_all();
}

grpc::Status OrchestratorServiceImpl::Admit(const grpc::ServerContext& context) {
  return deps_.gate ? deps_.gate->Admit(context) : grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::Explore(grpc::ServerContext* context,
                                              const v1::ExploreRequest* request,
                                              grpc::ServerWriter<v1::ExploreEvent>* writer) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  ExploreConfig config = config_.explore;
  if (request->sweep_degrees() != 0) config.sweep_degrees = request->sweep_degrees();
  if (request->sweep_steps() != 0) config.sweep_steps = request->sweep_steps();
  // The memory learns from an exploration's looks as from a search's.
  config.update_memory = config_.episode.update_memory;
  config.visibility = config_.episode.visibility;
  config.memory_policy = config_.episode.memory_policy;
  if (absl::Status s = config.Validate(); !s.ok()) {
    // Only the sweep comes from the request; the rest is the orchestrator's own configuration.
    for (const char* field : {"sweep_degrees", "sweep_steps"}) {
      if (absl::StartsWith(s.message(), field)) return ToGrpcStatus(OfField(s, field));
    }
    return ToGrpcStatus(s);
  }
  if (request->has_stale_after()) {
    const google::protobuf::Duration& d = request->stale_after();
    if (d.seconds() < 0 || d.nanos() < 0 || d.nanos() > 999999999) {
      return ToGrpcStatus(runtime::InvalidField(
          "stale_after", absl::StrCat("stale_after must be a duration of at least 0, got ",
                                      d.seconds(), " s ", d.nanos(), " ns")));
    }
  }
  std::shared_ptr<Exploration> exploration;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (std::optional<RunningEpisode> running = StillRunning()) {
      return EpisodeRunningError(
          running->id, running->target,
          absl::StrCat("episode ", running->id, " is running; explore when it ends"));
    }
    if (exploring_) {
      return ExplorationRunningError(
          exploration_->id, absl::StrCat("exploration ", exploration_->id, " is already running"));
    }
    if (taking_robot_) return RobotBeingTaken();
    // The exploration holds the robot from here: no episode or other exploration starts. The
    // last exploration's thread ended when it cleared exploring_; joined before it is replaced.
    if (exploration_ != nullptr && exploration_->thread.joinable()) exploration_->thread.join();
    exploration = std::make_shared<Exploration>();
    exploration->id = NewId("ex");
    exploration_ = exploration;
    exploring_ = true;
  }
  // Numbered and stated as they come; the last one says how it ended.
  const auto append = [exploration](v1::ExploreEvent event) {
    std::lock_guard<std::mutex> lock(exploration->mu);
    event.set_exploration_id(exploration->id);
    event.set_sequence(static_cast<int64_t>(exploration->events.size()) + 1);
    if (event.state() == v1::EXPLORATION_STATE_UNSPECIFIED)
      event.set_state(event.done() ? v1::EXPLORATION_STATE_DONE : v1::EXPLORATION_STATE_RUNNING);
    exploration->events.push_back(std::move(event));
    exploration->changed.notify_all();
  };
  const auto finish = [exploration, append](const absl::Status& outcome) {
    if (!outcome.ok()) {
      v1::ExploreEvent last;
      last.set_state(outcome.code() == absl::StatusCode::kCancelled
                         ? v1::EXPLORATION_STATE_CANCELLED
                         : v1::EXPLORATION_STATE_FAILED);
      last.set_message(std::string(outcome.message()));
      append(last);
    }
    std::lock_guard<std::mutex> lock(exploration->mu);
    exploration->outcome = outcome;
    exploration->done = true;
    exploration->changed.notify_all();
  };
  absl::StatusOr<RobotSession*> session = Robot();
  if (!session.ok()) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      exploring_ = false;
    }
    finish(session.status());
    return ToGrpcStatus(session.status());
  }
  RobotSession* robot = *session;
  ExploreScope scope;
  scope.waypoints.assign(request->waypoint_ids().begin(), request->waypoint_ids().end());
  if (request->has_stale_after()) {
    scope.stale_after = absl::Nanoseconds(
        TimeUtil::DurationToNanoseconds(request->stale_after()));
  }
  log::Info("exploration started", {{"exploration", exploration->id}});
  // On its own thread, like an episode: the robot does not stop when the client goes away.
  exploration->thread = std::thread([this, exploration, robot, scope, config, append, finish] {
    const absl::Status status = orchestrator::Explore(
        *robot, *deps_.planning, *deps_.perception, *deps_.memory, scope, config,
        [&append](const v1::ExploreEvent& event) { append(event); }, exploration->cancel);
    log::Info("exploration finished", {{"exploration", exploration->id}, {"outcome", status}});
    {
      std::lock_guard<std::mutex> lock(mu_);
      exploring_ = false;
      if (!status.ok() && status.code() != absl::StatusCode::kCancelled &&
          status.code() != absl::StatusCode::kInvalidArgument) {
        std::lock_guard<std::mutex> robot_lock(robot_ptr_mu_);
        robot_.reset();  // reconnect next time
      }
    }
    finish(status);
  });
  return FollowExploration(context, exploration, writer, 0);
}

grpc::Status OrchestratorServiceImpl::FollowExploration(
    grpc::ServerContext* context, const std::shared_ptr<Exploration>& exploration,
    grpc::ServerWriter<v1::ExploreEvent>* writer, int64_t skip) {
  size_t sent = static_cast<size_t>(std::max<int64_t>(0, skip));
  while (true) {
    std::vector<v1::ExploreEvent> batch;
    bool done = false;
    absl::Status outcome;
    {
      std::unique_lock<std::mutex> lock(exploration->mu);
      exploration->changed.wait_for(lock, std::chrono::milliseconds(200), [&] {
        return exploration->events.size() > sent || exploration->done;
      });
      for (size_t i = sent; i < exploration->events.size(); ++i)
        batch.push_back(exploration->events[i]);
      sent = std::max(sent, exploration->events.size());
      done = exploration->done;
      outcome = exploration->outcome;
    }
    for (const v1::ExploreEvent& event : batch) {
      // The client left: the exploration goes on without it.
      if (!writer->Write(event))
        return grpc::Status(grpc::StatusCode::CANCELLED, "the client went away");
    }
    if (done) return ToGrpcStatus(outcome);
    if (context->IsCancelled())
      return grpc::Status(grpc::StatusCode::CANCELLED, "the client went away");
  }
}

absl::StatusOr<std::shared_ptr<OrchestratorServiceImpl::Exploration>>
OrchestratorServiceImpl::FindExploration(const std::string& exploration_id) {
  if (exploration_id.empty())
    return runtime::InvalidField("exploration_id", "exploration_id is required");
  std::lock_guard<std::mutex> lock(mu_);
  if (exploration_ == nullptr || exploration_->id != exploration_id) {
    return runtime::WithResourceInfo(
        absl::NotFoundError(absl::StrCat(
            "no exploration ", exploration_id,
            exploration_ == nullptr ? " (none since the orchestrator started)"
                                    : absl::StrCat(" (the last one is ", exploration_->id, ")"))),
        "losae.v1.Exploration", exploration_id);
  }
  return exploration_;
}

grpc::Status OrchestratorServiceImpl::WatchExploration(
    grpc::ServerContext* context, const v1::WatchExplorationRequest* request,
    grpc::ServerWriter<v1::ExploreEvent>* writer) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  if (request->from_sequence() < 0) {
    return ToGrpcStatus(runtime::InvalidField(
        "from_sequence",
        absl::StrCat("from_sequence must not be negative, got ", request->from_sequence())));
  }
  absl::StatusOr<std::shared_ptr<Exploration>> exploration =
      FindExploration(request->exploration_id());
  if (!exploration.ok()) return ToGrpcStatus(exploration.status());
  return FollowExploration(context, *exploration, writer, request->from_sequence());
}

grpc::Status OrchestratorServiceImpl::CancelExploration(
    grpc::ServerContext* context, const v1::CancelExplorationRequest* request,
    v1::CancelExplorationResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  absl::StatusOr<std::shared_ptr<Exploration>> found = FindExploration(request->exploration_id());
  if (!found.ok()) return ToGrpcStatus(found.status());
  Exploration& exploration = **found;
  exploration.cancel = true;
  std::unique_lock<std::mutex> lock(exploration.mu);
  // The robot stops at the end of the motion under way; wait for the exploration to say so.
  exploration.changed.wait_for(lock, std::chrono::seconds(60), [&] { return exploration.done; });
  response->set_state(exploration.events.empty() ? v1::EXPLORATION_STATE_RUNNING
                                                 : exploration.events.back().state());
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::FindObject(grpc::ServerContext* context,
                                                 const v1::FindObjectRequest* request,
                                                 grpc::ServerWriter<v1::EpisodeEvent>* writer) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  if (absl::Status s = ValidateFind(*request); !s.ok()) return ToGrpcStatus(s);
  absl::StatusOr<std::vector<MemoryObject>> objects = deps_.memory->List();
  if (!objects.ok()) return ToGrpcStatus(objects.status());
  if (objects->empty()) {
    return ToGrpcStatus(runtime::WithErrorInfo(
        absl::FailedPreconditionError(
            "the object memory is empty: explore first (Explore, or `losae explore`)"),
        "MEMORY_EMPTY"));
  }
  // A share with nothing remembered in it is searched by its coverage alone (a fleet's robot
  // sent to the places no memory points at); without a coverage of every waypoint there would be
  // nothing to search.
  const bool covers_every_waypoint =
      request->coverage() == v1::COVERAGE_EVERY_WAYPOINT ||
      (request->coverage() == v1::COVERAGE_UNSPECIFIED &&
       config_.episode.search.coverage == search::Coverage::kEveryWaypoint);
  if (request->waypoint_ids_size() > 0 && !covers_every_waypoint) {
    const std::set<std::string> share(request->waypoint_ids().begin(),
                                      request->waypoint_ids().end());
    if (std::none_of(objects->begin(), objects->end(),
                     [&](const MemoryObject& o) { return share.count(o.waypoint_id) > 0; })) {
      return ToGrpcStatus(runtime::WithErrorInfo(
          absl::FailedPreconditionError(
              "nothing is remembered at the waypoints of waypoint_ids and the coverage is "
              "remembered places only: explore them first (Explore with waypoint_ids)"),
          "MEMORY_EMPTY"));
    }
  }
  // Before the robot moves: a target the detector cannot recognise would walk the whole farm.
  absl::StatusOr<v1::ResolveTargetResponse> resolution = resolver_.Resolve(request->target_label());
  if (!resolution.ok()) return ToGrpcStatus(resolution.status());
  if (resolution->resolved_label().empty()) {
    return ToGrpcStatus(UnknownTargetError(request->target_label(), *resolution));
  }
  auto active = std::make_shared<Active>();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (std::optional<RunningEpisode> running = StillRunning()) {
      return EpisodeRunningError(running->id, running->target,
                                 absl::StrCat("episode ", running->id, " is running on this robot (",
                                              running->target, "); one at a time"));
    }
    if (exploring_) {
      return ExplorationRunningError(exploration_->id,
                                     "the robot is exploring; search when it is done");
    }
    if (taking_robot_) return RobotBeingTaken();
    taking_robot_ = true;
  }
  // Connected outside mu_: GetEpisode, Watch, Cancel and the map calls do not wait for it.
  absl::StatusOr<RobotSession*> session = Robot();
  {
    std::lock_guard<std::mutex> lock(mu_);
    taking_robot_ = false;
    if (!session.ok()) return ToGrpcStatus(session.status());
    RobotSession* robot = *session;
    if (absl::Status s = ValidateShare(*request, robot->graph()); !s.ok()) return ToGrpcStatus(s);
    if (active_ != nullptr && active_->thread.joinable()) active_->thread.join();
    v1::Episode episode;
    episode.set_id(NewId("ep"));
    *episode.mutable_request() = *request;
    if (resolution->resolved_label() != request->target_label()) {
      episode.set_asked_target(request->target_label());
      episode.mutable_request()->set_target_label(resolution->resolved_label());
    }
    episode.set_target_match(resolution->match());
    if (episode.request().method().empty())
      episode.mutable_request()->set_method(planning::kDefaultObjective);
    *episode.mutable_started() = NowTimestamp();
    episode.set_state(v1::EPISODE_STATE_REASONING);
    active->snapshot = episode;
    // Not kept for later: the episode is refused, not run, while the store is away.
    if (absl::Status s = deps_.store->Save(episode, /*keep_until_back=*/false); !s.ok())
      return ToGrpcStatus(s);
    active_ = active;
    log::Info("episode started", {{"episode", episode.id()},
                                  {"target", episode.request().target_label()},
                                  {"method", episode.request().method()}});
    active->thread = std::thread([this, active, robot, episode] {
      EpisodeRunner runner(
          {robot, deps_.reasoning.get(), deps_.planning.get(), deps_.perception.get(),
           deps_.memory.get(), deps_.learned.get()},
          config_.episode, [this, active](const v1::Episode& e) { Publish(active, e); },
          active->cancel, [active](const v1::EpisodeEvent& e) { PublishLive(active, e); });
      // The deadline: a watchdog cancels an episode that runs too long.
      std::thread watchdog([this, active] {
        std::unique_lock<std::mutex> lock(active->mu);
        if (!active->changed.wait_for(lock, absl::ToChronoMilliseconds(config_.episode_deadline),
                                      [&] { return active->done; })) {
          active->cancel = true;
        }
      });
      const v1::Episode finished = runner.Run(episode);
      watchdog.join();
      Record(finished);
      log::Info("episode finished", {{"episode", finished.id()},
                                     {"state", v1::EpisodeState_Name(finished.state())},
                                     {"distance_m", finished.distance_walked()}});
    });
  }
  return Follow(context, active, writer);
}

grpc::Status OrchestratorServiceImpl::ResolveTarget(grpc::ServerContext* context,
                                                    const v1::ResolveTargetRequest* request,
                                                    v1::ResolveTargetResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  absl::StatusOr<int> suggestions = reasoning::SuggestionCount(request->max_suggestions());
  if (!suggestions.ok()) return ToGrpcStatus(suggestions.status());
  absl::StatusOr<v1::ResolveTargetResponse> resolution =
      resolver_.Resolve(request->text(), *suggestions);
  if (!resolution.ok()) return ToGrpcStatus(resolution.status());
  *response = *std::move(resolution);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::Follow(grpc::ServerContext* context,
                                             const std::shared_ptr<Active>& active,
                                             grpc::ServerWriter<v1::EpisodeEvent>* writer,
                                             int64_t skip) {
  int sent = static_cast<int>(std::min<int64_t>(skip, std::numeric_limits<int>::max()));
  int64_t live_sent = 0;
  while (true) {
    std::vector<v1::EpisodeEvent> batch;
    bool done = false;
    {
      std::unique_lock<std::mutex> lock(active->mu);
      active->changed.wait_for(lock, std::chrono::milliseconds(200), [&] {
        return active->snapshot.events_size() > sent || active->live_seq > live_sent ||
               active->done;
      });
      for (int i = sent; i < active->snapshot.events_size(); ++i)
        batch.push_back(active->snapshot.events(i));
      sent = std::max(sent, active->snapshot.events_size());
      // Only the newest live event, and only while no kept event has superseded it.
      if (active->live_seq > live_sent && active->live_after == sent && !active->done)
        batch.push_back(active->live);
      live_sent = active->live_seq;
      done = active->done;
    }
    for (const v1::EpisodeEvent& event : batch) {
      // The client left: the episode goes on without it (a tablet on flaky Wi-Fi re-attaches).
      if (!writer->Write(event))
        return grpc::Status(grpc::StatusCode::CANCELLED, "the client went away");
    }
    if (done) return grpc::Status::OK;
    if (context->IsCancelled())
      return grpc::Status(grpc::StatusCode::CANCELLED, "the client went away");
  }
}

grpc::Status OrchestratorServiceImpl::WatchEpisode(grpc::ServerContext* context,
                                                   const v1::WatchEpisodeRequest* request,
                                                   grpc::ServerWriter<v1::EpisodeEvent>* writer) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  if (request->episode_id().empty())
    return ToGrpcStatus(runtime::InvalidField("episode_id", "episode_id is required"));
  if (request->from_sequence() < 0) {
    return ToGrpcStatus(runtime::InvalidField(
        "from_sequence",
        absl::StrCat("from_sequence must not be negative, got ", request->from_sequence())));
  }
  // Kept events are numbered from 1 in order: the first to send is at index from_sequence.
  const int64_t skip = request->from_sequence();
  if (std::shared_ptr<Active> active = Running(request->episode_id()))
    return Follow(context, active, writer, skip);
  absl::StatusOr<v1::Episode> episode = deps_.store->Get(request->episode_id());
  if (!episode.ok()) return ToGrpcStatus(EpisodeLookupError(episode.status(), request->episode_id()));
  for (int64_t i = skip; i < episode->events_size(); ++i) {
    if (!writer->Write(episode->events(static_cast<int>(i)))) break;
  }
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::GetEpisode(grpc::ServerContext* context,
                                                 const v1::GetEpisodeRequest* request,
                                                 v1::Episode* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  if (request->episode_id().empty())
    return ToGrpcStatus(runtime::InvalidField("episode_id", "episode_id is required"));
  if (std::shared_ptr<Active> active = Running(request->episode_id())) {
    std::lock_guard<std::mutex> lock(active->mu);
    *response = active->snapshot;
    return grpc::Status::OK;
  }
  absl::StatusOr<v1::Episode> episode = deps_.store->Get(request->episode_id());
  if (!episode.ok()) return ToGrpcStatus(EpisodeLookupError(episode.status(), request->episode_id()));
  *response = *std::move(episode);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::ListEpisodes(grpc::ServerContext* context,
                                                   const v1::ListEpisodesRequest* request,
                                                   v1::ListEpisodesResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  absl::StatusOr<v1::ListEpisodesResponse> page = ListEpisodesPage(*deps_.store, *request);
  if (!page.ok()) return ToGrpcStatus(page.status());
  *response = *std::move(page);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::CancelEpisode(grpc::ServerContext* context,
                                                    const v1::CancelEpisodeRequest* request,
                                                    v1::CancelEpisodeResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  if (request->episode_id().empty())
    return ToGrpcStatus(runtime::InvalidField("episode_id", "episode_id is required"));
  if (std::shared_ptr<Active> active = Running(request->episode_id())) {
    std::unique_lock<std::mutex> lock(active->mu);
    active->cancel = true;
    // The robot stops at the end of the motion under way; wait for the episode to say so.
    active->changed.wait_for(lock, std::chrono::seconds(60), [&] { return active->done; });
    response->set_state(active->snapshot.state());
    return grpc::Status::OK;
  }
  absl::StatusOr<v1::Episode> episode = deps_.store->Get(request->episode_id());
  if (!episode.ok()) return ToGrpcStatus(EpisodeLookupError(episode.status(), request->episode_id()));
  response->set_state(episode->state());  // already over: nothing to cancel
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::ListObjects(grpc::ServerContext* context,
                                                  const v1::ListObjectsRequest* request,
                                                  v1::ListObjectsResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  // 0 = every object, as before pagination; a token without a size takes pages of 100.
  absl::StatusOr<int> size =
      PageSize(request->page_size(), request->page_token().empty() ? -1 : 100);
  if (!size.ok()) return ToGrpcStatus(OfField(size.status(), "page_size"));
  const std::string fingerprint =
      FilterFingerprint(absl::StrCat("objects|", request->label(), "|", request->waypoint_id()));
  int64_t after_id = 0;
  if (!request->page_token().empty()) {
    absl::StatusOr<PagePosition> after = DecodePageToken(request->page_token(), fingerprint);
    if (!after.ok()) return ToGrpcStatus(OfField(after.status(), "page_token"));
    after_id = after->object_id;
  }
  absl::StatusOr<std::vector<MemoryObject>> objects = deps_.memory->List(
      request->label(), request->waypoint_id(), after_id, *size < 0 ? -1 : *size + 1);
  if (!objects.ok()) return ToGrpcStatus(objects.status());
  const bool more = *size >= 0 && static_cast<int>(objects->size()) > *size;
  if (more) objects->resize(static_cast<size_t>(*size));
  for (const MemoryObject& o : *objects) *response->add_objects() = ToSeenObject(o);
  if (more)
    response->set_next_page_token(EncodePageToken({0, "", objects->back().id}, fingerprint));
  return grpc::Status::OK;
}

namespace {

// Holds one of a bounded number of drawing slots; `held()` is false when all were taken.
class DrawingSlot {
 public:
  DrawingSlot(std::atomic<int>& in_use, int limit) : in_use_(in_use) {
    held_ = in_use_.fetch_add(1) < limit;
    if (!held_) in_use_.fetch_sub(1);
  }
  ~DrawingSlot() {
    if (held_) in_use_.fetch_sub(1);
  }
  DrawingSlot(const DrawingSlot&) = delete;
  DrawingSlot& operator=(const DrawingSlot&) = delete;
  bool held() const { return held_; }

 private:
  std::atomic<int>& in_use_;
  bool held_ = false;
};

}  // namespace

absl::StatusOr<std::string> OrchestratorServiceImpl::DrawOnMap(
    const std::function<absl::StatusOr<std::string>(const v1::WaypointGraph&,
                                                    const std::vector<v1::SeenObject>&)>& draw) {
  absl::StatusOr<v1::WaypointGraph> map = Map();
  if (!map.ok()) return map.status();
  absl::StatusOr<std::vector<v1::SeenObject>> objects = RememberedObjects();
  if (!objects.ok()) return objects.status();
  DrawingSlot slot(drawings_, kMaxDrawings);
  if (!slot.held()) {
    return runtime::WithRetryInfo(
        absl::ResourceExhaustedError("other map pictures are being drawn; try again in a moment"),
        absl::Milliseconds(500));
  }
  return draw(*map, *objects);
}

grpc::Status OrchestratorServiceImpl::GetEpisodeMap(grpc::ServerContext* context,
                                                    const v1::GetEpisodeMapRequest* request,
                                                    v1::GetEpisodeMapResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  absl::StatusOr<mapviz::PictureSize> size = mapviz::CheckSize(request->width(), request->height());
  if (!size.ok()) return ToGrpcStatus(OfPictureSize(size.status()));
  if (request->episode_id().empty())
    return ToGrpcStatus(runtime::InvalidField("episode_id", "episode_id is required"));
  v1::Episode episode;
  if (std::shared_ptr<Active> active = Running(request->episode_id())) {
    std::lock_guard<std::mutex> lock(active->mu);
    episode = active->snapshot;
  } else {
    absl::StatusOr<v1::Episode> stored = deps_.store->Get(request->episode_id());
    if (!stored.ok()) return ToGrpcStatus(EpisodeLookupError(stored.status(), request->episode_id()));
    episode = *std::move(stored);
  }
  absl::StatusOr<std::string> png =
      DrawOnMap([&](const v1::WaypointGraph& map, const std::vector<v1::SeenObject>& objects) {
        return mapviz::DrawEpisodePng(map, "", episode, objects, *size);
      });
  if (!png.ok()) return ToGrpcStatus(png.status());
  response->set_png(*std::move(png));
  response->set_width(size->width);
  response->set_height(size->height);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::GetFarmMap(grpc::ServerContext* context,
                                                 const v1::GetFarmMapRequest* request,
                                                 v1::GetFarmMapResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  absl::StatusOr<mapviz::PictureSize> size = mapviz::CheckSize(request->width(), request->height());
  if (!size.ok()) return ToGrpcStatus(OfPictureSize(size.status()));
  absl::StatusOr<std::string> png =
      DrawOnMap([&](const v1::WaypointGraph& map, const std::vector<v1::SeenObject>& objects) {
        return mapviz::DrawFarmPng(map, "", objects, *size);
      });
  if (!png.ok()) return ToGrpcStatus(png.status());
  response->set_png(*std::move(png));
  response->set_width(size->width);
  response->set_height(size->height);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::GetFarm(grpc::ServerContext* context,
                                              const v1::GetFarmRequest*,
                                              v1::GetFarmResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  absl::StatusOr<v1::WaypointGraph> map = Map();
  if (!map.ok()) return ToGrpcStatus(map.status());
  absl::StatusOr<std::vector<v1::SeenObject>> objects = RememberedObjects();
  if (!objects.ok()) return ToGrpcStatus(objects.status());
  std::map<std::string, v1::FarmRoom*> rooms;
  for (const v1::Waypoint& w : map->waypoints()) {
    if (w.room().empty()) continue;
    v1::FarmRoom*& room = rooms[w.room()];
    if (room == nullptr) {
      room = response->add_rooms();
      room->set_name(w.room());
    }
    room->add_waypoint_ids(w.id());
  }
  *response->mutable_map() = *std::move(map);
  for (v1::SeenObject& o : *objects) *response->add_objects() = std::move(o);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::GetRobotStatus(grpc::ServerContext* context,
                                                     const v1::GetRobotStatusRequest* request,
                                                     v1::GetRobotStatusResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  const LearnedTimes times = TimesToPriceWith(deps_.learned.get(), config_.episode.robot_key,
                                              config_.episode.search.time,
                                              config_.episode.learn_times);
  TimeModelToProto(times, response->mutable_time_model());
  response->set_look_around_seconds(
      search::LookAroundSeconds(times.model, config_.episode.search.looks));
  if (request->connect()) {
    bool take = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      // A search or an exploration holds the robot already; another request is taking it.
      // Otherwise Robot() takes it, or takes it again if it changed hands since (a lease lost,
      // motors off), as the next search would.
      take = !taking_robot_ && !exploring_ && !StillRunning().has_value();
      if (take) taking_robot_ = true;
    }
    if (take) {
      absl::StatusOr<RobotSession*> taken = Robot();
      std::lock_guard<std::mutex> lock(mu_);
      taking_robot_ = false;
      if (!taken.ok()) {
        response->set_error(runtime::WithoutAddresses(taken.status().message()));
        return grpc::Status::OK;
      }
    }
  }
  std::shared_ptr<RobotSession> session;
  {
    std::lock_guard<std::mutex> lock(robot_ptr_mu_);
    session = robot_;
  }
  if (session == nullptr) return grpc::Status::OK;
  response->set_connected(true);
  // The robot's own answer, without the session's recoveries: those belong to whoever holds it.
  absl::StatusOr<spot::RobotStatus> status = session->robot().Status();
  if (!status.ok()) {
    response->set_error(runtime::WithoutAddresses(status.status().message()));
    return grpc::Status::OK;
  }
  response->set_motors_on(status->motors_on);
  response->set_localized(status->localized);
  // The waypoint GraphNav localized at, or else the one nearest the pose (what a search would
  // start from).
  if (session->graph().IndexOf(status->waypoint_id).has_value()) {
    response->set_waypoint_id(status->waypoint_id);
  } else if (status->localized) {
    response->set_waypoint_id(session->graph().id(
        session->NearestWaypoint(status->map_pose.x, status->map_pose.y)));
  }
  response->set_holding_item(status->holding_item);
  response->set_lease_problem(status->lease_problem);
  v1::EstopState* estop = response->mutable_estop();
  estop->set_mode(status->estop.mode);
  estop->set_stop_level(status->estop.level);
  estop->set_details(status->estop.details);
  estop->set_own_endpoint(status->estop.own_endpoint);
  if (status->estop.last_check_in.has_value())
    *estop->mutable_last_check_in() = TimestampOf(*status->estop.last_check_in);
  estop->set_keep_alive_problem(status->estop.keep_alive_problem);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::ForgetObjects(grpc::ServerContext* context,
                                                    const v1::ForgetObjectsRequest* request,
                                                    v1::ForgetObjectsResponse* response) {
  if (grpc::Status admitted = Admit(*context); !admitted.ok()) return admitted;
  if (request->all()) {
    absl::StatusOr<int> removed = deps_.memory->Clear();
    if (!removed.ok()) return ToGrpcStatus(removed.status());
    response->set_removed(*removed);
    return grpc::Status::OK;
  }
  if (request->object_ids().empty()) {
    return ToGrpcStatus(
        runtime::InvalidField("object_ids", "name object_ids to forget, or set all"));
  }
  std::vector<int64_t> ids;
  for (const std::string& id : request->object_ids()) {
    int64_t n = 0;
    if (id.size() < 2 || id[0] != 'o' || !absl::SimpleAtoi(id.substr(1), &n)) {
      return ToGrpcStatus(runtime::InvalidField(
          "object_ids", absl::StrCat("\"", id, "\" is not an object id (like o12)")));
    }
    ids.push_back(n);
  }
  absl::StatusOr<int> removed = deps_.memory->Forget(ids);
  if (!removed.ok()) return ToGrpcStatus(removed.status());
  response->set_removed(*removed);
  return grpc::Status::OK;
}

}  // namespace losae::orchestrator
