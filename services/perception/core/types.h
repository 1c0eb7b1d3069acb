// The perception core's vocabulary: pinhole intrinsics, pixel boxes, detections, depth images.
// OpenCV and plain structs only: the gRPC adapter converts the proto messages into these.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_TYPES_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_TYPES_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "common/geometry/se3.h"
#include "opencv2/core.hpp"

namespace losae::perception {

struct Intrinsics {
  double fx = 0;
  double fy = 0;
  double cx = 0;
  double cy = 0;

  // Focal lengths positive and every value finite.
  absl::Status Validate() const;
  // The camera-frame point (x right, y down, z forward) of pixel (u, v) at optical depth z.
  geometry::Vec3 BackProject(double u, double v, double z) const;
  // False when the point is behind the camera.
  bool Project(const geometry::Vec3& p, double* u, double* v) const;
};

// Pixels, x to the right and y down; x_max and y_max are exclusive.
struct Box {
  double x_min = 0;
  double y_min = 0;
  double x_max = 0;
  double y_max = 0;

  double width() const { return x_max - x_min; }
  double height() const { return y_max - y_min; }
  double area() const { return width() > 0 && height() > 0 ? width() * height() : 0; }
  double centre_x() const { return (x_min + x_max) / 2; }
  double centre_y() const { return (y_min + y_max) / 2; }
  // Finite, non-empty and inside a cols × rows image.
  absl::Status ValidateIn(int cols, int rows) const;
  // The integer pixel rectangle it covers, clipped to the image.
  cv::Rect PixelRect(int cols, int rows) const;
  // Grown by `fraction` of its size on every side, clipped to the image.
  Box Expanded(double fraction, int cols, int rows) const;
};

double IntersectionOverUnion(const Box& a, const Box& b);

struct Detection {
  std::string label;
  double confidence = 0;
  Box box;
  int marker_id = -1;
};

// Aligned depth: CV_16UC1, metres = value / scale, 0 = no reading.
struct DepthImage {
  cv::Mat values;
  double scale = 1000.0;

  bool empty() const { return values.empty(); }
  // Metres at a pixel, 0 when there is no reading.
  double MetresAt(int row, int col) const { return values.at<uint16_t>(row, col) / scale; }
};

// The camera's view: intrinsics, aligned depth, and optionally its pose in the map frame.
struct CameraView {
  Intrinsics intrinsics;
  DepthImage depth;
  std::optional<geometry::Se3> map_T_camera;
};

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_TYPES_H_
