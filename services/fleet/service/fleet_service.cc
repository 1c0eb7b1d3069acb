#include "services/fleet/service/fleet_service.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "common/logging/log.h"
#include "common/runtime/grpc_status.h"
#include "services/orchestrator/core/episode_listing.h"
#include "services/orchestrator/core/proto_time.h"
#include "services/orchestrator/core/target_resolution.h"
#include "services/orchestrator/service/find_request.h"

namespace losae::fleet {

using runtime::ToGrpcStatus;

FleetServiceImpl::FleetServiceImpl(FleetDeps deps, FleetSearchConfig config)
    : deps_(std::move(deps)), config_(std::move(config)) {}

FleetServiceImpl::~FleetServiceImpl() {
  std::shared_ptr<Active> active;
  {
    std::lock_guard<std::mutex> lock(mu_);
    active = active_;
  }
  if (active == nullptr) return;
  active->search->Cancel();
  if (active->thread.joinable()) active->thread.join();
}

std::shared_ptr<FleetServiceImpl::Active> FleetServiceImpl::Running(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  if (active_ == nullptr) return nullptr;
  std::lock_guard<std::mutex> episode_lock(active_->mu);
  if (active_->done || active_->snapshot.id() != id) return nullptr;
  return active_;
}

grpc::Status FleetServiceImpl::Follow(grpc::ServerContext* context,
                                      const std::shared_ptr<Active>& active,
                                      grpc::ServerWriter<v1::EpisodeEvent>* writer, int64_t skip) {
  int64_t sent = skip;
  std::unique_lock<std::mutex> lock(active->mu);
  for (;;) {
    active->changed.wait_for(lock, std::chrono::milliseconds(200), [&] {
      return active->done || active->snapshot.events_size() > sent;
    });
    std::vector<v1::EpisodeEvent> batch;
    for (; sent < active->snapshot.events_size(); ++sent)
      batch.push_back(active->snapshot.events(static_cast<int>(sent)));
    const bool done = active->done;
    lock.unlock();
    for (const v1::EpisodeEvent& event : batch) {
      // A reader gone does not stop the search: it re-attaches with WatchEpisode.
      if (!writer->Write(event)) return grpc::Status::OK;
    }
    if (done) return grpc::Status::OK;
    if (context->IsCancelled()) return grpc::Status::OK;
    lock.lock();
  }
}

grpc::Status FleetServiceImpl::FindObject(grpc::ServerContext* context,
                                          const v1::FindObjectRequest* request,
                                          grpc::ServerWriter<v1::EpisodeEvent>* writer) {
  if (grpc::Status admitted = runtime::Admit(deps_.gate, *context); !admitted.ok()) return admitted;
  if (absl::Status s = orchestrator::ValidateFind(*request); !s.ok()) return ToGrpcStatus(s);
  // Every robot runs the same detector: the first that answers resolves the words.
  std::optional<v1::ResolveTargetResponse> resolution;
  std::vector<std::string> unanswered;
  for (size_t r = 0; r < deps_.orchestrators.size() && !resolution.has_value(); ++r) {
    absl::StatusOr<v1::ResolveTargetResponse> got =
        deps_.orchestrators[r]->ResolveTarget(request->target_label());
    if (got.ok()) {
      resolution = *std::move(got);
    } else {
      unanswered.push_back(absl::StrCat(deps_.robots[r].name, ": ", got.status().message()));
    }
  }
  if (!resolution.has_value()) {
    return ToGrpcStatus(runtime::WithErrorInfo(
        absl::UnavailableError(absl::StrCat("no robot of the fleet answers (",
                                            absl::StrJoin(unanswered, "; "), ")")),
        "NO_ROBOT"));
  }
  if (resolution->resolved_label().empty()) {
    return ToGrpcStatus(orchestrator::UnknownTargetError(request->target_label(), *resolution));
  }
  auto active = std::make_shared<Active>();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (active_ != nullptr) {
      std::lock_guard<std::mutex> episode_lock(active_->mu);
      if (!active_->done) {
        return ToGrpcStatus(runtime::WithErrorInfo(
            absl::FailedPreconditionError(absl::StrCat(
                "fleet episode ", active_->snapshot.id(), " is searching (",
                active_->snapshot.request().target_label(), "); one at a time")),
            "EPISODE_RUNNING",
            {{"episode_id", active_->snapshot.id()},
             {"target_label", active_->snapshot.request().target_label()}}));
      }
    }
    if (active_ != nullptr && active_->thread.joinable()) active_->thread.join();
    v1::Episode episode;
    episode.set_id(orchestrator::NewId("fl"));
    *episode.mutable_request() = *request;
    if (resolution->resolved_label() != request->target_label()) {
      episode.set_asked_target(request->target_label());
      episode.mutable_request()->set_target_label(resolution->resolved_label());
    }
    episode.set_target_match(resolution->match());
    *episode.mutable_started() = orchestrator::NowTimestamp();
    episode.set_state(v1::EPISODE_STATE_REASONING);
    if (absl::Status s = deps_.store->Save(episode, /*keep_until_back=*/false); !s.ok())
      return ToGrpcStatus(s);
    active->snapshot = episode;
    active->search = std::make_unique<FleetSearch>(
        Members(), deps_.reasoning.get(), config_,
        [this, active](const v1::Episode& now) {
          {
            std::lock_guard<std::mutex> episode_lock(active->mu);
            active->snapshot = now;
          }
          active->changed.notify_all();
          if (absl::Status s = deps_.store->Save(now); !s.ok()) {
            log::Warning("the fleet episode is not saved yet",
                         {{"episode", now.id()}, {"error", s}});
          }
        });
    active_ = active;
    log::Info("fleet episode started", {{"episode", episode.id()},
                                        {"target", episode.request().target_label()},
                                        {"robots", static_cast<int>(deps_.robots.size())}});
    active->thread = std::thread([this, active, episode] {
      const v1::Episode finished = active->search->Run(episode);
      if (absl::Status s = deps_.store->Save(finished); !s.ok())
        log::Warning("the finished fleet episode is not saved yet", {{"episode", finished.id()}, {"error", s}});
      {
        std::lock_guard<std::mutex> episode_lock(active->mu);
        active->snapshot = finished;
        active->done = true;
      }
      active->changed.notify_all();
    });
  }
  return Follow(context, active, writer, 0);
}

grpc::Status FleetServiceImpl::WatchEpisode(grpc::ServerContext* context,
                                            const v1::WatchEpisodeRequest* request,
                                            grpc::ServerWriter<v1::EpisodeEvent>* writer) {
  if (grpc::Status admitted = runtime::Admit(deps_.gate, *context); !admitted.ok()) return admitted;
  if (request->episode_id().empty())
    return ToGrpcStatus(runtime::InvalidField("episode_id", "episode_id is required"));
  if (request->from_sequence() < 0) {
    return ToGrpcStatus(runtime::InvalidField(
        "from_sequence",
        absl::StrCat("from_sequence must not be negative, got ", request->from_sequence())));
  }
  if (std::shared_ptr<Active> active = Running(request->episode_id()))
    return Follow(context, active, writer, request->from_sequence());
  absl::StatusOr<v1::Episode> episode = deps_.store->Get(request->episode_id());
  if (!episode.ok()) return ToGrpcStatus(orchestrator::EpisodeLookupError(episode.status(), request->episode_id()));
  for (int64_t i = request->from_sequence(); i < episode->events_size(); ++i) {
    if (!writer->Write(episode->events(static_cast<int>(i)))) break;
  }
  return grpc::Status::OK;
}

grpc::Status FleetServiceImpl::GetEpisode(grpc::ServerContext* context,
                                          const v1::GetEpisodeRequest* request,
                                          v1::Episode* response) {
  if (grpc::Status admitted = runtime::Admit(deps_.gate, *context); !admitted.ok()) return admitted;
  if (request->episode_id().empty())
    return ToGrpcStatus(runtime::InvalidField("episode_id", "episode_id is required"));
  if (std::shared_ptr<Active> active = Running(request->episode_id())) {
    std::lock_guard<std::mutex> lock(active->mu);
    *response = active->snapshot;
    return grpc::Status::OK;
  }
  absl::StatusOr<v1::Episode> episode = deps_.store->Get(request->episode_id());
  if (!episode.ok()) return ToGrpcStatus(orchestrator::EpisodeLookupError(episode.status(), request->episode_id()));
  *response = *std::move(episode);
  return grpc::Status::OK;
}

grpc::Status FleetServiceImpl::ListEpisodes(grpc::ServerContext* context,
                                            const v1::ListEpisodesRequest* request,
                                            v1::ListEpisodesResponse* response) {
  if (grpc::Status admitted = runtime::Admit(deps_.gate, *context); !admitted.ok()) return admitted;
  absl::StatusOr<v1::ListEpisodesResponse> page =
      orchestrator::ListEpisodesPage(*deps_.store, *request);
  if (!page.ok()) return ToGrpcStatus(page.status());
  *response = *std::move(page);
  return grpc::Status::OK;
}

grpc::Status FleetServiceImpl::CancelEpisode(grpc::ServerContext* context,
                                             const v1::CancelEpisodeRequest* request,
                                             v1::CancelEpisodeResponse* response) {
  if (grpc::Status admitted = runtime::Admit(deps_.gate, *context); !admitted.ok()) return admitted;
  if (request->episode_id().empty())
    return ToGrpcStatus(runtime::InvalidField("episode_id", "episode_id is required"));
  if (std::shared_ptr<Active> active = Running(request->episode_id())) {
    active->search->Cancel();
    std::unique_lock<std::mutex> lock(active->mu);
    // Each robot stops at the end of the motion under way; wait for the search to say so.
    active->changed.wait_for(lock, std::chrono::seconds(60), [&] { return active->done; });
    response->set_state(active->snapshot.state());
    return grpc::Status::OK;
  }
  absl::StatusOr<v1::Episode> episode = deps_.store->Get(request->episode_id());
  if (!episode.ok()) return ToGrpcStatus(orchestrator::EpisodeLookupError(episode.status(), request->episode_id()));
  response->set_state(episode->state());
  return grpc::Status::OK;
}

std::vector<FleetMember> FleetServiceImpl::Members() {
  std::vector<FleetMember> members;
  for (size_t r = 0; r < deps_.robots.size(); ++r)
    members.push_back({deps_.robots[r].name, deps_.robots[r].address, deps_.orchestrators[r].get()});
  return members;
}

grpc::Status FleetServiceImpl::Explore(grpc::ServerContext* context,
                                       const v1::ExploreRequest* request,
                                       grpc::ServerWriter<v1::ExploreEvent>* writer) {
  if (grpc::Status admitted = runtime::Admit(deps_.gate, *context); !admitted.ok()) return admitted;
  bool reader_gone = false;
  // Each robot's exploration goes on without a reader, as a robot's does: so does this one.
  const absl::Status explored =
      ExploreWithFleet(Members(), *request, config_.time, [&](const v1::ExploreEvent& event) {
        if (!reader_gone && !writer->Write(event)) reader_gone = true;
      });
  if (explored.code() == absl::StatusCode::kInvalidArgument)
    return ToGrpcStatus(runtime::WithFieldViolation(explored, "waypoint_ids", explored.message()));
  return ToGrpcStatus(explored);
}

grpc::Status FleetServiceImpl::ListRobots(grpc::ServerContext* context,
                                          const v1::ListRobotsRequest*,
                                          v1::ListRobotsResponse* response) {
  if (grpc::Status admitted = runtime::Admit(deps_.gate, *context); !admitted.ok()) return admitted;
  const size_t n = deps_.robots.size();
  std::vector<RobotOrchestrator*> orchestrators;
  for (const std::unique_ptr<RobotOrchestrator>& o : deps_.orchestrators) orchestrators.push_back(o.get());
  const std::vector<absl::StatusOr<v1::GetRobotStatusResponse>> answers =
      AskStatus(orchestrators, /*connect=*/false);
  std::map<std::string, std::string> parts;
  std::string fleet_episode;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (active_ != nullptr) {
      bool done;
      {
        std::lock_guard<std::mutex> episode_lock(active_->mu);
        done = active_->done;
        fleet_episode = active_->snapshot.id();
      }
      if (!done) parts = active_->search->RunningParts();
    }
  }
  for (size_t r = 0; r < n; ++r) {
    v1::FleetRobot* robot = response->add_robots();
    robot->set_name(deps_.robots[r].name);
    robot->set_address(deps_.robots[r].address);
    robot->set_reachable(answers[r].ok());
    if (answers[r].ok()) {
      *robot->mutable_status() = *answers[r];
    } else {
      robot->set_error(runtime::WithoutAddresses(answers[r].status().message()));
    }
    if (auto it = parts.find(deps_.robots[r].name); it != parts.end()) {
      robot->set_fleet_episode_id(fleet_episode);
      robot->set_episode_id(it->second);
    }
  }
  return grpc::Status::OK;
}

}  // namespace losae::fleet
