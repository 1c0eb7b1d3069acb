// Where a detected object is in 3-D: the foreground depth cluster inside its box (or mask), back-
// projected through the pinhole intrinsics, and averaged around its per-axis median — robust to
// depth holes and to the background and ground pixels every box also holds.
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
  // The position is the mean of the foreground points this close to their per-axis median.
  double inlier_radius_m = 0.2;
  // With the camera pose, pixels this close to the height of the surface the object stands on are
  // not the object; that surface is found among the pixels up to `support_context` (a fraction of
  // the box's size) around the box.
  double support_band_m = 0.02;
  double support_context = 0.3;

  absl::Status Validate() const;
};

// The object's depth: the densest depth cluster among the valid readings in the box's centre (the
// whole box when the centre has none). NOT_FOUND when the box holds no depth reading.
absl::StatusOr<double> SeedDepth(const Box& box, const DepthImage& depth, const cv::Mat& mask,
                                 const LocalizationConfig& config);

// The map-frame height of the surface (ground, table) under the object: the most common height,
// in centimetre bins, of the pixels around the box that lie at least 3 cm below the median height
// of the box's middle. nullopt without a camera pose, or when nothing around the box lies below the
// object.
std::optional<double> SupportHeight(const Box& box, const CameraView& view, double seed_depth,
                                    const LocalizationConfig& config, double context_fraction);
// The map-frame height of a pixel's depth reading (needs the camera pose).
double PixelHeight(const CameraView& view, int row, int col);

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
