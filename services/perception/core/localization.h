// Where a detected object is in 3-D: the foreground depth cluster inside its box (or mask), back-
// projected through the pinhole intrinsics and taken as the per-axis median — robust to depth holes
// and to the background and ground pixels every box also holds.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_LOCALIZATION_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_LOCALIZATION_H_

#include <optional>

#include "absl/status/statusor.h"
#include "common/geometry/se3.h"
#include "opencv2/core.hpp"
#include "services/perception/core/types.h"

namespace losae::perception {

struct LocalizationConfig {
  // The seed depth comes from this central fraction of the box (by side).
  double inner_fraction = 0.5;
  // Pixels within this of the seed depth belong to the object.
  double depth_tolerance_m = 0.15;
  double min_depth_m = 0.1;
  double max_depth_m = 10.0;
  int min_points = 10;

  absl::Status Validate() const;
};

// The object's depth: the densest depth cluster among the valid readings in the box's centre (the
// whole box when the centre has none). NOT_FOUND when the box holds no depth reading.
absl::StatusOr<double> SeedDepth(const Box& box, const DepthImage& depth, const cv::Mat& mask,
                                 const LocalizationConfig& config);

struct Localization {
  geometry::Vec3 camera;
  std::optional<geometry::Vec3> map;  // when the camera pose is known
  int points = 0;                     // foreground pixels that contributed
  double seed_depth_m = 0;
};

// `mask` (optional, CV_8UC1 of the image's size): only its non-zero pixels count.
absl::StatusOr<Localization> Localize(const Box& box, const CameraView& view,
                                      const LocalizationConfig& config, const cv::Mat& mask = {});

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_LOCALIZATION_H_
