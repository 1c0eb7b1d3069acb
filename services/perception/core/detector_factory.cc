#include "services/perception/core/detector_factory.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace losae::perception {

std::vector<std::string> DetectorNames() { return {"aruco", "yolo"}; }

absl::Status DetectorConfig::Validate() const {
  if (detector == "aruco") {
    if (label_map_path.empty()) {
      return absl::InvalidArgumentError(
          "the aruco detector needs --label_map (a label map or world file)");
    }
    return aruco.Validate();
  }
  if (detector == "yolo") return yolo.Validate();
  return absl::InvalidArgumentError(absl::StrCat(
      "unknown detector \"", detector, "\" (known: ", absl::StrJoin(DetectorNames(), ", "), ")"));
}

absl::StatusOr<std::unique_ptr<Detector>> CreateDetector(const DetectorConfig& config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (config.detector == "yolo") {
    absl::StatusOr<std::unique_ptr<YoloDetector>> yolo = YoloDetector::Create(config.yolo);
    if (!yolo.ok()) return yolo.status();
    return std::unique_ptr<Detector>(std::move(*yolo));
  }
  absl::StatusOr<LabelMap> labels = LoadLabelMapFile(config.label_map_path);
  if (!labels.ok()) return labels.status();
  absl::StatusOr<std::unique_ptr<ArucoDetector>> aruco =
      ArucoDetector::Create(*std::move(labels), config.aruco);
  if (!aruco.ok()) return aruco.status();
  return std::unique_ptr<Detector>(std::move(*aruco));
}

}  // namespace losae::perception
