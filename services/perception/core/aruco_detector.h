// ArUco (DICT_4X4_250) markers as object detections: a tagged tool is found without a trained
// model. The confidence is measured on each marker — how cleanly its cells read against the
// dictionary codeword, how square it appears and how many pixels it spans — so partial, occluded,
// skewed or tiny markers score lower than a clean, face-on one.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_ARUCO_DETECTOR_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_ARUCO_DETECTOR_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/perception/core/detector.h"
#include "services/perception/core/label_map.h"

namespace losae::perception {

struct ArucoConfig {
  double min_confidence = 0.8;
  // Markers spanning at least this many pixels a side get full size credit; smaller ones less.
  double full_confidence_side_px = 16;
  // Markers of one id whose boxes touch (the top and a side of one tagged box) become one
  // detection.
  bool merge_adjacent = true;

  absl::Status Validate() const;
};

// Per-marker quality terms in [0, 1]; the confidence is their product.
struct MarkerQuality {
  double cells = 0;  // cell contrast margin, less for every cell that disagrees with the codeword
  double shape = 0;  // sqrt(shortest side / longest side)
  double size = 0;   // side length against full_confidence_side_px
  int cell_errors = 0;
  double confidence() const { return cells * shape * size; }
};

class ArucoDetector final : public Detector {
 public:
  static absl::StatusOr<std::unique_ptr<ArucoDetector>> Create(LabelMap labels,
                                                               const ArucoConfig& config);
  ~ArucoDetector() override;

  std::string name() const override { return "aruco"; }
  std::vector<std::string> Labels() const override;
  double default_min_confidence() const override { return config_.min_confidence; }
  absl::StatusOr<std::vector<Detection>> Detect(const cv::Mat& rgb,
                                                double min_confidence) const override;

  // Every marker of the dictionary in the image with its quality, known to the label map or not.
  struct Marker {
    int id = -1;
    std::vector<cv::Point2f> corners;  // top-left, top-right, bottom-right, bottom-left
    MarkerQuality quality;
  };
  absl::StatusOr<std::vector<Marker>> FindMarkers(const cv::Mat& rgb) const;

 private:
  struct Impl;
  ArucoDetector(LabelMap labels, const ArucoConfig& config);

  LabelMap labels_;
  ArucoConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_ARUCO_DETECTOR_H_
