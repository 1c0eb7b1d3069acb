// Thin gRPC adapter of the reasoning backends.
#ifndef LOSAE_SERVICES_REASONING_SERVICE_REASONING_SERVICE_H_
#define LOSAE_SERVICES_REASONING_SERVICE_REASONING_SERVICE_H_

#include "common/runtime/access_gate.h"
#include "absl/time/time.h"
#include "losae/v1/reasoning.grpc.pb.h"
#include "services/reasoning/core/scorer_factory.h"

namespace losae::reasoning {

class ReasoningServiceImpl final : public v1::ReasoningService::Service {
 public:
  ReasoningServiceImpl(ScorerSet scorers, absl::Duration default_deadline)
      : scorers_(std::move(scorers)), default_deadline_(default_deadline) {}

  grpc::Status ScoreObjects(grpc::ServerContext* context, const v1::ScoreObjectsRequest* request,
                            v1::ScoreObjectsResponse* response) override;
  grpc::Status ScoreRooms(grpc::ServerContext* context, const v1::ScoreRoomsRequest* request,
                          v1::ScoreRoomsResponse* response) override;
  grpc::Status Similarity(grpc::ServerContext* context, const v1::SimilarityRequest* request,
                          v1::SimilarityResponse* response) override;
  grpc::Status ResolveLabel(grpc::ServerContext* context, const v1::ResolveLabelRequest* request,
                            v1::ResolveLabelResponse* response) override;

  // Checks each call's token and rate first (none: open, as in tests). Not owned.
  void set_gate(runtime::AccessGate* gate) { gate_ = gate; }

 private:
  // A validated request: its backend, its distinct labels, and the time it must end by.
  struct Query {
    Scorer* scorer;
    std::vector<std::string> labels;
    absl::Time deadline;
  };
  absl::StatusOr<Query> Prepare(const grpc::ServerContext& context, const std::string& target,
                                const google::protobuf::RepeatedPtrField<std::string>& labels,
                                absl::string_view field, const std::string& backend) const;
  absl::Time Deadline(const grpc::ServerContext& context) const;

  ScorerSet scorers_;
  absl::Duration default_deadline_;
  runtime::AccessGate* gate_ = nullptr;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_SERVICE_REASONING_SERVICE_H_
