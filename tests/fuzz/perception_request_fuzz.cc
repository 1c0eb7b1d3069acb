// libFuzzer: Detect and SegmentAndGrasp as perception serves them — any bytes protobuf parses as
// either request (the first byte chooses), through the request checks, the image and depth
// decoding, the ArUco detector, localization, segmentation and the grasp proposal. Decoding is
// capped at 256 × 256 pixels here so that each input runs in milliseconds (the cap itself is a
// validated flag). Nothing may crash, and a refusal names what is wrong.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "losae/v1/perception.pb.h"
#include "services/perception/core/aruco_detector.h"
#include "services/perception/service/perception_requests.h"

namespace {

const losae::perception::Detector& TheDetector() {
  static const std::unique_ptr<losae::perception::ArucoDetector> detector = [] {
    auto made = losae::perception::ArucoDetector::Create({{0, "hammer"}, {7, "nails"}}, {});
    if (!made.ok()) __builtin_trap();
    return *std::move(made);
  }();
  return *detector;
}

void Check(const absl::Status& status) {
  if (!status.ok() && status.message().empty()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  losae::perception::PerceptionConfig config;
  config.max_image_pixels = 256 * 256;
  const bool detect = data[0] % 2 == 0;
  ++data;
  --size;
  if (detect) {
    losae::v1::DetectRequest request;
    if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
    losae::v1::DetectResponse response;
    Check(losae::perception::HandleDetect(TheDetector(), config, request, &response));
  } else {
    losae::v1::SegmentAndGraspRequest request;
    if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
    losae::v1::SegmentAndGraspResponse response;
    Check(losae::perception::HandleSegmentAndGrasp(config, request, &response));
  }
  return 0;
}
