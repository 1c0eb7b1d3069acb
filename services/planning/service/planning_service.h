// Thin gRPC adapter of the planner: proto ↔ domain conversion and nothing else.
#ifndef LOSAE_SERVICES_PLANNING_SERVICE_PLANNING_SERVICE_H_
#define LOSAE_SERVICES_PLANNING_SERVICE_PLANNING_SERVICE_H_

#include "common/runtime/access_gate.h"
#include "absl/status/statusor.h"
#include "losae/v1/planning.grpc.pb.h"
#include "services/planning/core/planner.h"

namespace losae::planning {

struct PlanningInput {
  PlanningGraph graph;
  PlanQuery query;
};

absl::StatusOr<PlanningInput> FromProto(const v1::PlanSearchRequest& request,
                                        const PlannerConfig& config);
void ToProto(const Plan& plan, v1::PlanSearchResponse* response);

class PlanningServiceImpl final : public v1::PlanningService::Service {
 public:
  explicit PlanningServiceImpl(Planner planner) : planner_(std::move(planner)) {}
  // Checks each call's token and rate first (none: open, as in tests). Not owned.
  void set_gate(runtime::AccessGate* gate) { gate_ = gate; }

  grpc::Status PlanSearch(grpc::ServerContext* context, const v1::PlanSearchRequest* request,
                          v1::PlanSearchResponse* response) override;

 private:
  Planner planner_;
  runtime::AccessGate* gate_ = nullptr;
};

}  // namespace losae::planning

#endif  // LOSAE_SERVICES_PLANNING_SERVICE_PLANNING_SERVICE_H_
