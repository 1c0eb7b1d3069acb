// Object detectors, chosen by name (detector_factory.h). Implementations are safe to call from
// several threads at once.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_DETECTOR_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_DETECTOR_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "opencv2/core.hpp"
#include "services/perception/core/types.h"

namespace losae::perception {

class Detector {
 public:
  virtual ~Detector() = default;

  virtual std::string name() const = 0;
  // Every label the detector can report, sorted.
  virtual std::vector<std::string> Labels() const = 0;
  // Used when a caller gives no threshold (the paper's 0.8).
  virtual double default_min_confidence() const = 0;
  // Detections in an RGB image (CV_8UC3) with confidence ≥ min_confidence, most confident first.
  virtual absl::StatusOr<std::vector<Detection>> Detect(const cv::Mat& rgb,
                                                        double min_confidence) const = 0;
};

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_DETECTOR_H_
