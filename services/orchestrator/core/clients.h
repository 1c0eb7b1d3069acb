// The orchestrator's outbound services behind small interfaces: reasoning, planning, perception.
// The gRPC implementations put a deadline on every call and retry UNAVAILABLE with backoff; tests
// substitute fakes.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_CLIENTS_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_CLIENTS_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/runtime/channel.h"
#include "losae/v1/perception.pb.h"
#include "losae/v1/planning.pb.h"
#include "losae/v1/reasoning.pb.h"

namespace losae::orchestrator {

class ReasoningClient {
 public:
  virtual ~ReasoningClient() = default;
  virtual absl::StatusOr<v1::ScoreObjectsResponse> ScoreObjects(
      const v1::ScoreObjectsRequest& request) = 0;
  virtual absl::StatusOr<v1::ScoreRoomsResponse> ScoreRooms(
      const v1::ScoreRoomsRequest& request) = 0;
  virtual absl::StatusOr<v1::SimilarityResponse> Similarity(
      const v1::SimilarityRequest& request) = 0;
  virtual absl::StatusOr<v1::ResolveLabelResponse> ResolveLabel(
      const v1::ResolveLabelRequest& request) = 0;
};

class PlanningClient {
 public:
  virtual ~PlanningClient() = default;
  virtual absl::StatusOr<v1::PlanSearchResponse> PlanSearch(
      const v1::PlanSearchRequest& request) = 0;
};

class PerceptionClient {
 public:
  virtual ~PerceptionClient() = default;
  virtual absl::StatusOr<v1::DetectResponse> Detect(const v1::DetectRequest& request) = 0;
  virtual absl::StatusOr<v1::SegmentAndGraspResponse> SegmentAndGrasp(
      const v1::SegmentAndGraspRequest& request) = 0;
  virtual absl::StatusOr<v1::ListLabelsResponse> ListLabels() = 0;
};

struct ClientConfig {
  runtime::ChannelOptions channel;  // address and TLS
  absl::Duration deadline = absl::Seconds(20);
  int attempts = 3;  // on UNAVAILABLE
  absl::Duration first_backoff = absl::Milliseconds(200);
};

absl::StatusOr<std::unique_ptr<ReasoningClient>> MakeGrpcReasoningClient(
    const ClientConfig& config);
absl::StatusOr<std::unique_ptr<PlanningClient>> MakeGrpcPlanningClient(const ClientConfig& config);
absl::StatusOr<std::unique_ptr<PerceptionClient>> MakeGrpcPerceptionClient(
    const ClientConfig& config);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_CLIENTS_H_
