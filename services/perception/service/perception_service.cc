#include "services/perception/service/perception_service.h"

#include "absl/strings/str_cat.h"
#include "common/runtime/grpc_status.h"

namespace losae::perception {

absl::Status PerceptionServiceImpl::DoDetect(const v1::DetectRequest& request,
                                             v1::DetectResponse* response) const {
  return HandleDetect(*detector_, config_, request, response);
}

absl::Status PerceptionServiceImpl::DoSegmentAndGrasp(const v1::SegmentAndGraspRequest& request,
                                                      v1::SegmentAndGraspResponse* response) const {
  return HandleSegmentAndGrasp(config_, request, response);
}

absl::Status PerceptionServiceImpl::TakeSlot() {
  std::unique_lock<std::mutex> lock(slots_mu_);
  if (!slot_freed_.wait_for(lock, absl::ToChronoMilliseconds(config_.overload_wait),
                            [&] { return busy_ < config_.max_concurrent_requests; })) {
    return runtime::WithRetryInfo(
        runtime::WithErrorInfo(
            absl::ResourceExhaustedError(absl::StrCat(
                "perception is busy: ", busy_, " requests in flight (at most ",
                config_.max_concurrent_requests, ", --max_concurrent_requests); retry shortly")),
            "PERCEPTION_BUSY"),
        absl::Milliseconds(200));
  }
  ++busy_;
  return absl::OkStatus();
}

void PerceptionServiceImpl::ReleaseSlot() {
  {
    std::lock_guard<std::mutex> lock(slots_mu_);
    --busy_;
  }
  slot_freed_.notify_one();
}

grpc::Status PerceptionServiceImpl::InSlot(const std::function<absl::Status()>& work) {
  if (absl::Status busy = TakeSlot(); !busy.ok()) return runtime::ToGrpcStatus(busy);
  struct Release {
    PerceptionServiceImpl* service;
    ~Release() { service->ReleaseSlot(); }
  } release{this};
  return runtime::ToGrpcStatus(work());
}

grpc::Status PerceptionServiceImpl::Detect(grpc::ServerContext* context, const v1::DetectRequest* request,
                                           v1::DetectResponse* response) {
  if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
  return InSlot([&] { return DoDetect(*request, response); });
}

grpc::Status PerceptionServiceImpl::SegmentAndGrasp(grpc::ServerContext* context,
                                                    const v1::SegmentAndGraspRequest* request,
                                                    v1::SegmentAndGraspResponse* response) {
  if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
  return InSlot([&] { return DoSegmentAndGrasp(*request, response); });
}

grpc::Status PerceptionServiceImpl::ListLabels(grpc::ServerContext* context, const v1::ListLabelsRequest*,
                                               v1::ListLabelsResponse* response) {
  if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
  for (const std::string& label : detector_->Labels()) response->add_labels(label);
  response->set_detector(detector_->name());
  return grpc::Status::OK;
}

}  // namespace losae::perception
