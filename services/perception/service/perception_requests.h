// Perception's requests without gRPC: the checks, the decoding and the core calls of Detect and
// SegmentAndGrasp, proto in and proto out. The service runs them in a request slot; the CLI runs
// them in process; tests/fuzz/perception_request_fuzz.cc feeds them any bytes protobuf parses.
#ifndef LOSAE_SERVICES_PERCEPTION_SERVICE_PERCEPTION_REQUESTS_H_
#define LOSAE_SERVICES_PERCEPTION_SERVICE_PERCEPTION_REQUESTS_H_

#include <cstdint>
#include <optional>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "losae/v1/perception.pb.h"
#include "services/perception/core/detector.h"
#include "services/perception/core/grasp.h"
#include "services/perception/core/image_io.h"
#include "services/perception/core/localization.h"
#include "services/perception/core/segmentation.h"

namespace losae::perception {

struct PerceptionConfig {
  LocalizationConfig localization;
  SegmentationConfig segmentation;
  GripperConfig gripper;
  // Bounds on what one caller can make the service spend: pixels decoded per image, and requests
  // decoding or detecting at once (more wait up to `overload_wait`, then RESOURCE_EXHAUSTED).
  int max_image_pixels = static_cast<int>(kDefaultMaxImagePixels);
  int max_concurrent_requests = 2;
  absl::Duration overload_wait = absl::Seconds(2);

  absl::Status Validate() const;
};

// The request's pixels and camera, decoded and checked.
struct DecodedView {
  cv::Mat rgb;
  std::optional<CameraView> camera;  // when depth and intrinsics were given
};
absl::StatusOr<DecodedView> DecodeView(const v1::Image& image, const v1::DepthImage* depth,
                                       const v1::CameraIntrinsics* intrinsics,
                                       const v1::Pose* camera_pose, int64_t max_pixels);

// INVALID_ARGUMENT naming the field for a bad request; the core's status otherwise.
absl::Status HandleDetect(const Detector& detector, const PerceptionConfig& config,
                          const v1::DetectRequest& request, v1::DetectResponse* response);
absl::Status HandleSegmentAndGrasp(const PerceptionConfig& config,
                                   const v1::SegmentAndGraspRequest& request,
                                   v1::SegmentAndGraspResponse* response);

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_SERVICE_PERCEPTION_REQUESTS_H_
