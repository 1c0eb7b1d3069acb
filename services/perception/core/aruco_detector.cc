#include "services/perception/core/aruco_detector.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "opencv2/aruco.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::perception {
namespace {

constexpr int kCellPixels = 8;

double Distance(const cv::Point2f& a, const cv::Point2f& b) {
  return std::hypot(static_cast<double>(a.x - b.x), static_cast<double>(a.y - b.y));
}

Box BoundingBox(const std::vector<cv::Point2f>& corners, int cols, int rows) {
  Box box{1e18, 1e18, -1e18, -1e18};
  for (const cv::Point2f& p : corners) {
    box.x_min = std::min(box.x_min, static_cast<double>(p.x));
    box.y_min = std::min(box.y_min, static_cast<double>(p.y));
    box.x_max = std::max(box.x_max, static_cast<double>(p.x));
    box.y_max = std::max(box.y_max, static_cast<double>(p.y));
  }
  box.x_min = std::clamp(box.x_min, 0.0, static_cast<double>(cols));
  box.y_min = std::clamp(box.y_min, 0.0, static_cast<double>(rows));
  box.x_max = std::clamp(box.x_max, 0.0, static_cast<double>(cols));
  box.y_max = std::clamp(box.y_max, 0.0, static_cast<double>(rows));
  return box;
}

// Markers on adjacent faces of one object are apart by the faces' white margins: up to about half
// a marker side.
bool Touching(const Box& a, const Box& b) {
  const double slack = 0.5 * std::max({a.width(), a.height(), b.width(), b.height()});
  return a.x_min - slack <= b.x_max && b.x_min - slack <= a.x_max && a.y_min - slack <= b.y_max &&
         b.y_min - slack <= a.y_max;
}

}  // namespace

absl::Status ArucoConfig::Validate() const {
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    return absl::InvalidArgumentError("aruco: min_confidence must be in [0, 1]");
  }
  if (!(full_confidence_side_px > 0)) {
    return absl::InvalidArgumentError("aruco: full_confidence_side_px must be positive");
  }
  return absl::OkStatus();
}

struct ArucoDetector::Impl {
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::DetectorParameters> parameters;

  // Samples the marker's cells through its perspective and compares them with the codeword.
  MarkerQuality Measure(const cv::Mat& gray, int id, const std::vector<cv::Point2f>& corners,
                        const ArucoConfig& config) const {
    MarkerQuality q;
    const int bits = dictionary->markerSize;
    const int cells = bits + 2;
    const float side = static_cast<float>(cells * kCellPixels);
    const std::vector<cv::Point2f> canonical = {{0, 0}, {side, 0}, {side, side}, {0, side}};
    cv::Mat warped;
    cv::warpPerspective(gray, warped, cv::getPerspectiveTransform(corners, canonical),
                        cv::Size(static_cast<int>(side), static_cast<int>(side)), cv::INTER_LINEAR);
    const cv::Mat codeword = cv::aruco::Dictionary::getBitsFromByteList(
        dictionary->bytesList.rowRange(id, id + 1), bits);
    std::vector<double> value(static_cast<size_t>(cells * cells));
    std::vector<bool> white(value.size(), false);
    double white_sum = 0, black_sum = 0;
    int white_count = 0, black_count = 0;
    for (int r = 0; r < cells; ++r) {
      for (int c = 0; c < cells; ++c) {
        // The middle quarter of the cell only: at a few pixels per cell its edges blur into the
        // neighbours.
        const cv::Rect centre(c * kCellPixels + 3 * kCellPixels / 8,
                              r * kCellPixels + 3 * kCellPixels / 8, kCellPixels / 4,
                              kCellPixels / 4);
        const size_t k = static_cast<size_t>(r * cells + c);
        value[k] = cv::mean(warped(centre))[0];
        const bool border = r == 0 || c == 0 || r == cells - 1 || c == cells - 1;
        white[k] = !border && codeword.at<uint8_t>(r - 1, c - 1) != 0;
        (white[k] ? white_sum : black_sum) += value[k];
        (white[k] ? white_count : black_count) += 1;
      }
    }
    const double white_mean = white_count > 0 ? white_sum / white_count : 255;
    const double black_mean = black_count > 0 ? black_sum / black_count : 0;
    const double contrast = white_mean - black_mean;
    double margin_sum = 0;
    if (contrast > 8) {
      const double threshold = (white_mean + black_mean) / 2;
      for (size_t k = 0; k < value.size(); ++k) {
        const double margin =
            (white[k] ? value[k] - threshold : threshold - value[k]) / (contrast / 2);
        if (margin < 0) ++q.cell_errors;
        margin_sum += std::clamp(margin, 0.0, 1.0);
      }
      q.cells = margin_sum / static_cast<double>(value.size()) *
                std::max(0.0, 1.0 - static_cast<double>(q.cell_errors) /
                                        (dictionary->maxCorrectionBits + 1));
    } else {
      q.cell_errors = static_cast<int>(value.size());
    }
    double shortest = 1e18, longest = 0, total = 0;
    for (size_t i = 0; i < 4; ++i) {
      const double d = Distance(corners[i], corners[(i + 1) % 4]);
      shortest = std::min(shortest, d);
      longest = std::max(longest, d);
      total += d;
    }
    q.shape = longest > 0 ? std::sqrt(shortest / longest) : 0;
    q.size = std::clamp((total / 4 - 6) / (config.full_confidence_side_px - 6), 0.0, 1.0);
    return q;
  }
};

ArucoDetector::ArucoDetector(LabelMap labels, const ArucoConfig& config)
    : labels_(std::move(labels)), config_(config), impl_(std::make_unique<Impl>()) {}

ArucoDetector::~ArucoDetector() = default;

absl::StatusOr<std::unique_ptr<ArucoDetector>> ArucoDetector::Create(LabelMap labels,
                                                                     const ArucoConfig& config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (labels.empty()) return absl::InvalidArgumentError("aruco: the label map is empty");
  std::unique_ptr<ArucoDetector> detector(new ArucoDetector(std::move(labels), config));
  detector->impl_->dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_250);
  detector->impl_->parameters = cv::aruco::DetectorParameters::create();
  for (const auto& [id, label] : detector->labels_) {
    if (id < 0 || id >= detector->impl_->dictionary->bytesList.rows) {
      return absl::InvalidArgumentError(
          absl::StrCat("aruco: marker id ", id, " is not in DICT_4X4_250"));
    }
  }
  return detector;
}

std::vector<std::string> ArucoDetector::Labels() const {
  std::set<std::string> distinct;
  for (const auto& [id, label] : labels_) distinct.insert(label);
  return {distinct.begin(), distinct.end()};
}

absl::StatusOr<std::vector<ArucoDetector::Marker>> ArucoDetector::FindMarkers(
    const cv::Mat& rgb) const {
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    return absl::InvalidArgumentError("aruco: expected an RGB image");
  }
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  try {
    cv::aruco::detectMarkers(gray, impl_->dictionary, corners, ids, impl_->parameters);
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("aruco: detection failed: ", e.what()));
  }
  std::vector<Marker> markers;
  for (size_t i = 0; i < ids.size(); ++i) {
    markers.push_back({ids[i], corners[i], impl_->Measure(gray, ids[i], corners[i], config_)});
  }
  return markers;
}

absl::StatusOr<std::vector<Detection>> ArucoDetector::Detect(const cv::Mat& rgb,
                                                             double min_confidence) const {
  absl::StatusOr<std::vector<Marker>> markers = FindMarkers(rgb);
  if (!markers.ok()) return markers.status();
  std::vector<Detection> detections;
  for (const Marker& m : *markers) {
    auto label = labels_.find(m.id);
    if (label == labels_.end()) continue;  // not one of ours
    detections.push_back(
        {label->second, m.quality.confidence(), BoundingBox(m.corners, rgb.cols, rgb.rows), m.id});
  }
  // Until nothing changes: the faces of one tagged box may only touch through a third.
  for (bool merged = config_.merge_adjacent; merged;) {
    merged = false;
    for (size_t i = 0; i < detections.size() && !merged; ++i) {
      for (size_t j = i + 1; j < detections.size() && !merged; ++j) {
        Detection& a = detections[i];
        const Detection& b = detections[j];
        if (a.marker_id != b.marker_id || !Touching(a.box, b.box)) continue;
        a.box = {std::min(a.box.x_min, b.box.x_min), std::min(a.box.y_min, b.box.y_min),
                 std::max(a.box.x_max, b.box.x_max), std::max(a.box.y_max, b.box.y_max)};
        a.confidence = std::max(a.confidence, b.confidence);
        detections.erase(detections.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
      }
    }
  }
  detections.erase(
      std::remove_if(detections.begin(), detections.end(),
                     [&](const Detection& d) { return d.confidence < min_confidence; }),
      detections.end());
  std::sort(detections.begin(), detections.end(),
            [](const Detection& a, const Detection& b) { return a.confidence > b.confidence; });
  return detections;
}

}  // namespace losae::perception
