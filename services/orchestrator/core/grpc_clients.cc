#include <chrono>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/runtime/channel.h"
#include "common/logging/log.h"
#include "common/runtime/grpc_status.h"
#include "common/runtime/retry_call.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "losae/v1/perception.grpc.pb.h"
#include "losae/v1/planning.grpc.pb.h"
#include "losae/v1/reasoning.grpc.pb.h"
#include "services/orchestrator/core/clients.h"

namespace losae::orchestrator {
namespace {

// One call with a deadline, retried on UNAVAILABLE (the service restarting, the network dropping)
// with doubling backoff; other errors are the answer.
template <typename Response, typename Request, typename Method>
absl::StatusOr<Response> Call(const ClientConfig& config, const char* name, const Request& request,
                              Method method) {
  Response response;
  const grpc::Status status = runtime::CallUnaryRetryingUnavailable(
      config.attempts, config.first_backoff, config.deadline, &response,
      [&](grpc::ClientContext* context, Response* out) { return method(context, request, out); });
  if (status.ok()) return response;
  // The client sees which service failed, not where it runs; the log keeps the address. The
  // service's error details stay behind: they name its own request's fields and reasons, not the
  // orchestrator's client's.
  log::Warning("a service call failed", {{"call", std::string(name)},
                                         {"address", config.channel.address},
                                         {"error", status.error_message()}});
  return runtime::FromGrpcStatus(
      grpc::Status(status.error_code(),
                   runtime::WithoutAddresses(status.error_message(), {config.channel.address})),
      name);
}

class GrpcReasoning final : public ReasoningClient {
 public:
  GrpcReasoning(const ClientConfig& config, std::shared_ptr<grpc::Channel> channel)
      : config_(config), stub_(v1::ReasoningService::NewStub(std::move(channel))) {}
  absl::StatusOr<v1::ScoreObjectsResponse> ScoreObjects(const v1::ScoreObjectsRequest& r) override {
    return Call<v1::ScoreObjectsResponse>(
        config_, "reasoning.ScoreObjects", r,
        [&](auto* c, const auto& q, auto* a) { return stub_->ScoreObjects(c, q, a); });
  }
  absl::StatusOr<v1::ScoreRoomsResponse> ScoreRooms(const v1::ScoreRoomsRequest& r) override {
    return Call<v1::ScoreRoomsResponse>(
        config_, "reasoning.ScoreRooms", r,
        [&](auto* c, const auto& q, auto* a) { return stub_->ScoreRooms(c, q, a); });
  }
  absl::StatusOr<v1::SimilarityResponse> Similarity(const v1::SimilarityRequest& r) override {
    return Call<v1::SimilarityResponse>(
        config_, "reasoning.Similarity", r,
        [&](auto* c, const auto& q, auto* a) { return stub_->Similarity(c, q, a); });
  }
  absl::StatusOr<v1::ResolveLabelResponse> ResolveLabel(const v1::ResolveLabelRequest& r) override {
    return Call<v1::ResolveLabelResponse>(
        config_, "reasoning.ResolveLabel", r,
        [&](auto* c, const auto& q, auto* a) { return stub_->ResolveLabel(c, q, a); });
  }

 private:
  ClientConfig config_;
  std::unique_ptr<v1::ReasoningService::Stub> stub_;
};

class GrpcPlanning final : public PlanningClient {
 public:
  GrpcPlanning(const ClientConfig& config, std::shared_ptr<grpc::Channel> channel)
      : config_(config), stub_(v1::PlanningService::NewStub(std::move(channel))) {}
  absl::StatusOr<v1::PlanSearchResponse> PlanSearch(const v1::PlanSearchRequest& r) override {
    return Call<v1::PlanSearchResponse>(
        config_, "planning.PlanSearch", r,
        [&](auto* c, const auto& q, auto* a) { return stub_->PlanSearch(c, q, a); });
  }

 private:
  ClientConfig config_;
  std::unique_ptr<v1::PlanningService::Stub> stub_;
};

class GrpcPerception final : public PerceptionClient {
 public:
  GrpcPerception(const ClientConfig& config, std::shared_ptr<grpc::Channel> channel)
      : config_(config), stub_(v1::PerceptionService::NewStub(std::move(channel))) {}
  absl::StatusOr<v1::DetectResponse> Detect(const v1::DetectRequest& r) override {
    return Call<v1::DetectResponse>(
        config_, "perception.Detect", r,
        [&](auto* c, const auto& q, auto* a) { return stub_->Detect(c, q, a); });
  }
  absl::StatusOr<v1::SegmentAndGraspResponse> SegmentAndGrasp(
      const v1::SegmentAndGraspRequest& r) override {
    return Call<v1::SegmentAndGraspResponse>(
        config_, "perception.SegmentAndGrasp", r,
        [&](auto* c, const auto& q, auto* a) { return stub_->SegmentAndGrasp(c, q, a); });
  }
  absl::StatusOr<v1::ListLabelsResponse> ListLabels() override {
    return Call<v1::ListLabelsResponse>(
        config_, "perception.ListLabels", v1::ListLabelsRequest(),
        [&](auto* c, const auto& q, auto* a) { return stub_->ListLabels(c, q, a); });
  }

 private:
  ClientConfig config_;
  std::unique_ptr<v1::PerceptionService::Stub> stub_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<ReasoningClient>> MakeGrpcReasoningClient(
    const ClientConfig& config) {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = runtime::MakeChannel(config.channel);
  if (!channel.ok()) return channel.status();
  return std::make_unique<GrpcReasoning>(config, *std::move(channel));
}
absl::StatusOr<std::unique_ptr<PlanningClient>> MakeGrpcPlanningClient(const ClientConfig& config) {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = runtime::MakeChannel(config.channel);
  if (!channel.ok()) return channel.status();
  return std::make_unique<GrpcPlanning>(config, *std::move(channel));
}
absl::StatusOr<std::unique_ptr<PerceptionClient>> MakeGrpcPerceptionClient(
    const ClientConfig& config) {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = runtime::MakeChannel(config.channel);
  if (!channel.ok()) return channel.status();
  return std::make_unique<GrpcPerception>(config, *std::move(channel));
}

}  // namespace losae::orchestrator
