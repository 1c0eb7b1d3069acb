// YOLOv8 ONNX models through OpenCV DNN: letterbox to the model's square input, the
// [1, 4 + classes, N] output (cx, cy, w, h in input pixels, then one score per class), per-class
// non-maximum suppression, boxes mapped back to the original image.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_YOLO_DETECTOR_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_YOLO_DETECTOR_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/perception/core/detector.h"

namespace losae::perception {

struct YoloConfig {
  std::string model_path;
  // One class name per line, in the model's class order.
  std::string class_names_path;
  int input_size = 640;
  double min_confidence = 0.8;  // the paper's threshold
  double nms_iou = 0.45;

  absl::Status Validate() const;
};

// Where the original image sits in the letterboxed input: input = original * scale + (pad_x,
// pad_y).
struct Letterbox {
  double scale = 1;
  double pad_x = 0;
  double pad_y = 0;
};
Letterbox ComputeLetterbox(int cols, int rows, int input_size);

class YoloDetector final : public Detector {
 public:
  // Loads the model and runs it once on a blank input to check its output layout against the names.
  static absl::StatusOr<std::unique_ptr<YoloDetector>> Create(const YoloConfig& config);
  ~YoloDetector() override;

  std::string name() const override { return "yolo"; }
  std::vector<std::string> Labels() const override;
  double default_min_confidence() const override { return config_.min_confidence; }
  absl::StatusOr<std::vector<Detection>> Detect(const cv::Mat& rgb,
                                                double min_confidence) const override;

 private:
  struct Impl;
  explicit YoloDetector(const YoloConfig& config);

  YoloConfig config_;
  std::vector<std::string> class_names_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_YOLO_DETECTOR_H_
