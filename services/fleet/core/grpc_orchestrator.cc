#include <functional>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/logging/log.h"
#include "common/runtime/channel.h"
#include "common/runtime/grpc_status.h"
#include "common/runtime/retry_call.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "losae/v1/orchestrator.grpc.pb.h"
#include "services/fleet/core/fleet_clients.h"

namespace losae::fleet {

void StreamAbort::Set(std::function<void()> abort) {
  std::lock_guard<std::mutex> lock(mu_);
  abort_ = std::move(abort);
  if (aborted_ && abort_) abort_();
}

void StreamAbort::Clear() {
  std::lock_guard<std::mutex> lock(mu_);
  abort_ = nullptr;
}

void StreamAbort::Abort() {
  std::lock_guard<std::mutex> lock(mu_);
  aborted_ = true;
  if (abort_) abort_();
}

namespace {

class GrpcRobotOrchestrator final : public RobotOrchestrator {
  using Stub = v1::SearchOrchestrator::Stub;

 public:
  GrpcRobotOrchestrator(OrchestratorClientConfig config, std::shared_ptr<grpc::Channel> channel)
      : config_(std::move(config)), stub_(v1::SearchOrchestrator::NewStub(channel)) {}

  absl::StatusOr<v1::ResolveTargetResponse> ResolveTarget(const std::string& text) override {
    v1::ResolveTargetRequest request;
    request.set_text(text);
    return Unary("ResolveTarget", &Stub::ResolveTarget, request, config_.deadline);
  }
  absl::StatusOr<v1::GetFarmResponse> GetFarm() override {
    return Unary("GetFarm", &Stub::GetFarm, v1::GetFarmRequest(), config_.deadline);
  }
  absl::StatusOr<v1::GetRobotStatusResponse> RobotStatus(bool connect) override {
    v1::GetRobotStatusRequest request;
    request.set_connect(connect);
    return Unary("GetRobotStatus", &Stub::GetRobotStatus, request,
                 connect ? config_.connect_deadline : config_.deadline);
  }
  absl::StatusOr<v1::Episode> GetEpisode(const std::string& id) override {
    v1::GetEpisodeRequest request;
    request.set_episode_id(id);
    return Unary("GetEpisode", &Stub::GetEpisode, request, config_.deadline);
  }
  absl::Status CancelEpisode(const std::string& id) override {
    v1::CancelEpisodeRequest request;
    request.set_episode_id(id);
    return Unary("CancelEpisode", &Stub::CancelEpisode, request, config_.deadline).status();
  }
  absl::Status FindObject(const v1::FindObjectRequest& request,
                          const std::function<void(const v1::EpisodeEvent&)>& on_event,
                          StreamAbort* abort) override {
    return Stream<v1::EpisodeEvent>(
        "FindObject", config_.episode_deadline, abort, on_event,
        [&](grpc::ClientContext* c) { return stub_->FindObject(c, request); });
  }
  absl::Status Explore(const v1::ExploreRequest& request,
                       const std::function<void(const v1::ExploreEvent&)>& on_event,
                       StreamAbort* abort) override {
    return Stream<v1::ExploreEvent>(
        "Explore", config_.exploration_deadline, abort, on_event,
        [&](grpc::ClientContext* c) { return stub_->Explore(c, request); });
  }

 private:
  template <typename Request, typename Response>
  absl::StatusOr<Response> Unary(const char* name,
                                 grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&,
                                                              Response*),
                                 const Request& request, absl::Duration deadline) {
    Response response;
    const grpc::Status status = runtime::CallUnaryRetryingUnavailable(
        config_.attempts, config_.first_backoff, deadline, &response,
        [&](grpc::ClientContext* context, Response* out) {
          return std::invoke(method, *stub_, context, request, out);
        });
    if (status.ok()) return response;
    return Converted(name, status);
  }
  template <typename Event, typename Open>
  absl::Status Stream(const char* name, absl::Duration deadline, StreamAbort* abort,
                      const std::function<void(const Event&)>& on_event, Open open) {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + deadline));
    abort->Set([&context] { context.TryCancel(); });
    auto reader = open(&context);
    Event event;
    while (reader->Read(&event)) on_event(event);
    const grpc::Status status = reader->Finish();
    abort->Clear();
    return Converted(name, status);
  }
  // The fleet's client sees which call failed, not where the orchestrator runs; the log keeps it.
  absl::Status Converted(const char* name, const grpc::Status& status) {
    if (status.ok()) return absl::OkStatus();
    log::Warning("an orchestrator call failed", {{"call", std::string(name)},
                                                 {"address", config_.channel.address},
                                                 {"error", status.error_message()}});
    return runtime::FromGrpcStatus(
        grpc::Status(status.error_code(),
                     runtime::WithoutAddresses(status.error_message(), {config_.channel.address}),
                     status.error_details()),
        name);
  }

  const OrchestratorClientConfig config_;
  std::unique_ptr<Stub> stub_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<RobotOrchestrator>> MakeGrpcRobotOrchestrator(
    const OrchestratorClientConfig& config) {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = runtime::MakeChannel(config.channel);
  if (!channel.ok()) return channel.status();
  return std::make_unique<GrpcRobotOrchestrator>(config, *std::move(channel));
}

}  // namespace losae::fleet
