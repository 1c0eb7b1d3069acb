// Thin gRPC adapter of the perception core: request slots and status mapping around
// perception_requests.h.
#ifndef LOSAE_SERVICES_PERCEPTION_SERVICE_PERCEPTION_SERVICE_H_
#define LOSAE_SERVICES_PERCEPTION_SERVICE_PERCEPTION_SERVICE_H_

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>

#include "common/runtime/access_gate.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "losae/v1/perception.grpc.pb.h"
#include "services/perception/core/detector.h"
#include "services/perception/service/perception_requests.h"

namespace losae::perception {

class PerceptionServiceImpl final : public v1::PerceptionService::Service {
 public:
  PerceptionServiceImpl(std::unique_ptr<Detector> detector, const PerceptionConfig& config)
      : detector_(std::move(detector)), config_(config) {}

  grpc::Status Detect(grpc::ServerContext* context, const v1::DetectRequest* request,
                      v1::DetectResponse* response) override;
  grpc::Status SegmentAndGrasp(grpc::ServerContext* context,
                               const v1::SegmentAndGraspRequest* request,
                               v1::SegmentAndGraspResponse* response) override;
  grpc::Status ListLabels(grpc::ServerContext* context, const v1::ListLabelsRequest* request,
                          v1::ListLabelsResponse* response) override;

  // The same, without gRPC: the CLI runs them in-process.
  absl::Status DoDetect(const v1::DetectRequest& request, v1::DetectResponse* response) const;
  absl::Status DoSegmentAndGrasp(const v1::SegmentAndGraspRequest& request,
                                 v1::SegmentAndGraspResponse* response) const;

  // Checks each call's token and rate first (none: open, as in tests). Not owned.
  void set_gate(runtime::AccessGate* gate) { gate_ = gate; }

 private:
  // Takes one of the request slots, waiting up to overload_wait; RESOURCE_EXHAUSTED when none
  // frees up. ReleaseSlot gives it back.
  absl::Status TakeSlot();
  void ReleaseSlot();
  // Runs `work` in a slot (released however it ends), answering RESOURCE_EXHAUSTED when none frees.
  grpc::Status InSlot(const std::function<absl::Status()>& work);

  std::unique_ptr<Detector> detector_;
  PerceptionConfig config_;
  runtime::AccessGate* gate_ = nullptr;
  std::mutex slots_mu_;
  std::condition_variable slot_freed_;
  int busy_ = 0;
};

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_SERVICE_PERCEPTION_SERVICE_H_
