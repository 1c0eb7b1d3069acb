// Detectors by name: "aruco" (the default; needs a label map) or "yolo" (needs a model and names).
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_DETECTOR_FACTORY_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_DETECTOR_FACTORY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/perception/core/aruco_detector.h"
#include "services/perception/core/detector.h"
#include "services/perception/core/yolo_detector.h"

namespace losae::perception {

struct DetectorConfig {
  std::string detector = "aruco";
  std::string label_map_path;  // aruco: a label map or a world file
  ArucoConfig aruco;
  YoloConfig yolo;

  absl::Status Validate() const;
};

std::vector<std::string> DetectorNames();
absl::StatusOr<std::unique_ptr<Detector>> CreateDetector(const DetectorConfig& config);

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_DETECTOR_FACTORY_H_
