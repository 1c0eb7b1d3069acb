#include "services/perception/core/yolo_detector.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "opencv2/dnn.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::perception {
namespace {

absl::StatusOr<std::vector<std::string>> ReadClassNames(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("yolo: cannot open class names file ", path));
  std::vector<std::string> names;
  std::string line;
  while (std::getline(in, line)) {
    const std::string name(absl::StripAsciiWhitespace(line));
    if (!name.empty()) names.push_back(name);
  }
  if (names.empty())
    return absl::InvalidArgumentError(absl::StrCat("yolo: ", path, " names no classes"));
  return names;
}

std::string ShapeString(const cv::Mat& m) {
  std::vector<int> dims(m.size.p, m.size.p + m.dims);
  return absl::StrCat("[", absl::StrJoin(dims, ", "), "]");
}

}  // namespace

absl::Status YoloConfig::Validate() const {
  if (model_path.empty()) return absl::InvalidArgumentError("yolo: --model is required");
  if (class_names_path.empty())
    return absl::InvalidArgumentError("yolo: --class_names is required");
  if (input_size < 32 || input_size > 2048 || input_size % 32 != 0) {
    return absl::InvalidArgumentError("yolo: input_size must be a multiple of 32 in 32..2048");
  }
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    return absl::InvalidArgumentError("yolo: min_confidence must be in [0, 1]");
  }
  if (!(nms_iou > 0 && nms_iou <= 1))
    return absl::InvalidArgumentError("yolo: nms_iou must be in (0, 1]");
  return absl::OkStatus();
}

Letterbox ComputeLetterbox(int cols, int rows, int input_size) {
  Letterbox lb;
  lb.scale =
      std::min(static_cast<double>(input_size) / cols, static_cast<double>(input_size) / rows);
  const int new_cols = static_cast<int>(std::lround(cols * lb.scale));
  const int new_rows = static_cast<int>(std::lround(rows * lb.scale));
  // As Ultralytics pads: centred, the odd pixel at the bottom and right.
  lb.pad_x = std::lround((input_size - new_cols) / 2.0 - 0.1);
  lb.pad_y = std::lround((input_size - new_rows) / 2.0 - 0.1);
  return lb;
}

struct YoloDetector::Impl {
  // cv::dnn::Net::forward mutates the network: one inference at a time.
  mutable std::mutex mu;
  mutable cv::dnn::Net net;

  absl::StatusOr<cv::Mat> Forward(const cv::Mat& blob) const {
    std::lock_guard<std::mutex> lock(mu);
    try {
      net.setInput(blob);
      return net.forward().clone();
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("yolo: inference failed: ", e.what()));
    }
  }
};

YoloDetector::YoloDetector(const YoloConfig& config)
    : config_(config), impl_(std::make_unique<Impl>()) {}

YoloDetector::~YoloDetector() = default;

absl::StatusOr<std::unique_ptr<YoloDetector>> YoloDetector::Create(const YoloConfig& config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (!std::ifstream(config.model_path)) {
    return absl::NotFoundError(absl::StrCat("yolo: cannot open model ", config.model_path));
  }
  std::unique_ptr<YoloDetector> detector(new YoloDetector(config));
  absl::StatusOr<std::vector<std::string>> names = ReadClassNames(config.class_names_path);
  if (!names.ok()) return names.status();
  detector->class_names_ = *std::move(names);
  try {
    detector->impl_->net = cv::dnn::readNetFromONNX(config.model_path);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(
        "yolo: ", config.model_path, " is not a model OpenCV DNN can load: ", e.what()));
  }
  if (detector->impl_->net.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("yolo: ", config.model_path, " holds no network"));
  }
  detector->impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  detector->impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  const cv::Mat probe = cv::dnn::blobFromImage(
      cv::Mat(config.input_size, config.input_size, CV_8UC3, cv::Scalar(114, 114, 114)), 1 / 255.0);
  absl::StatusOr<cv::Mat> out = detector->impl_->Forward(probe);
  if (!out.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("yolo: ", config.model_path, " does not run on a 1×3×", config.input_size, "×",
                     config.input_size, " input: ", out.status().message()));
  }
  const int expected_rows = 4 + static_cast<int>(detector->class_names_.size());
  if (out->dims != 3 || out->size[0] != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("yolo: ", config.model_path, " outputs ", ShapeString(*out),
                     "; a YOLOv8 detection model outputs [1, 4 + classes, candidates]"));
  }
  if (out->size[1] != expected_rows) {
    return absl::InvalidArgumentError(absl::StrCat(
        "yolo: ", config.model_path, " outputs ", ShapeString(*out), ", i.e. ", out->size[1] - 4,
        " classes, but ", config.class_names_path, " names ", detector->class_names_.size()));
  }
  return detector;
}

std::vector<std::string> YoloDetector::Labels() const {
  std::set<std::string> distinct(class_names_.begin(), class_names_.end());
  return {distinct.begin(), distinct.end()};
}

absl::StatusOr<std::vector<Detection>> YoloDetector::Detect(const cv::Mat& rgb,
                                                            double min_confidence) const {
  if (rgb.empty() || rgb.type() != CV_8UC3)
    return absl::InvalidArgumentError("yolo: expected an RGB image");
  const int size = config_.input_size;
  const Letterbox lb = ComputeLetterbox(rgb.cols, rgb.rows, size);
  cv::Mat input(size, size, CV_8UC3, cv::Scalar(114, 114, 114));
  cv::Mat resized;
  const int new_cols = static_cast<int>(std::lround(rgb.cols * lb.scale));
  const int new_rows = static_cast<int>(std::lround(rgb.rows * lb.scale));
  cv::resize(rgb, resized, cv::Size(new_cols, new_rows), 0, 0, cv::INTER_LINEAR);
  resized.copyTo(
      input(cv::Rect(static_cast<int>(lb.pad_x), static_cast<int>(lb.pad_y), new_cols, new_rows)));
  // The image is already RGB, the order YOLOv8 was trained on: no channel swap.
  absl::StatusOr<cv::Mat> out = impl_->Forward(cv::dnn::blobFromImage(input, 1 / 255.0));
  if (!out.ok()) return out.status();
  const int rows = out->size[1];
  const int candidates = out->size[2];
  const cv::Mat table(rows, candidates, CV_32F, out->ptr<float>());
  const int classes = rows - 4;

  std::map<int, std::vector<cv::Rect2d>> boxes_by_class;
  std::map<int, std::vector<float>> scores_by_class;
  for (int j = 0; j < candidates; ++j) {
    int best = 0;
    float best_score = -1;
    for (int c = 0; c < classes; ++c) {
      const float s = table.at<float>(4 + c, j);
      if (s > best_score) {
        best_score = s;
        best = c;
      }
    }
    if (!(best_score >= min_confidence) || !std::isfinite(best_score)) continue;
    const double cx = table.at<float>(0, j), cy = table.at<float>(1, j);
    const double w = table.at<float>(2, j), h = table.at<float>(3, j);
    if (!(w > 0 && h > 0)) continue;
    boxes_by_class[best].emplace_back(cx - w / 2, cy - h / 2, w, h);
    scores_by_class[best].push_back(best_score);
  }
  std::vector<Detection> detections;
  for (auto& [cls, boxes] : boxes_by_class) {
    std::vector<int> keep;
    cv::dnn::NMSBoxes(boxes, scores_by_class[cls], static_cast<float>(min_confidence),
                      static_cast<float>(config_.nms_iou), keep);
    for (int k : keep) {
      const cv::Rect2d& b = boxes[static_cast<size_t>(k)];
      Box box{(b.x - lb.pad_x) / lb.scale, (b.y - lb.pad_y) / lb.scale,
              (b.x + b.width - lb.pad_x) / lb.scale, (b.y + b.height - lb.pad_y) / lb.scale};
      box.x_min = std::clamp(box.x_min, 0.0, static_cast<double>(rgb.cols));
      box.x_max = std::clamp(box.x_max, 0.0, static_cast<double>(rgb.cols));
      box.y_min = std::clamp(box.y_min, 0.0, static_cast<double>(rgb.rows));
      box.y_max = std::clamp(box.y_max, 0.0, static_cast<double>(rgb.rows));
      if (box.area() <= 0) continue;  // entirely in the padding
      detections.push_back({class_names_[static_cast<size_t>(cls)],
                            scores_by_class[cls][static_cast<size_t>(k)], box, -1});
    }
  }
  std::sort(detections.begin(), detections.end(),
            [](const Detection& a, const Detection& b) { return a.confidence > b.confidence; });
  return detections;
}

}  // namespace losae::perception
