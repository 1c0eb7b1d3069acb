// The target's pixels inside (and around) its box: depth separates the foreground cluster from what
// lies in front of or behind it, and GrabCut, seeded from that, refines the outline by colour where
// depth cannot tell (the ground the object stands on). The paper used Fast-SAM; no weights ship
// here.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_SEGMENTATION_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_SEGMENTATION_H_

#include <vector>

#include "absl/status/statusor.h"
#include "common/geometry/se3.h"
#include "opencv2/core.hpp"
#include "services/perception/core/localization.h"
#include "services/perception/core/types.h"

namespace losae::perception {

struct SegmentationConfig {
  LocalizationConfig depth;  // the seed depth and its tolerance
  // The region GrabCut sees: the box grown by this fraction on every side (a detector's box may be
  // smaller than the object, e.g. an ArUco tag on its face).
  double context_margin = 0.3;
  // ... and by at least this many pixels.
  double min_context_px = 24;
  int grabcut_iterations = 3;
  // GrabCut runs on at most this many pixels (the region is scaled down, the mask back up).
  int grabcut_max_pixels = 160 * 160;
  // At most this many points are returned (a regular subsample of the mask).
  int max_points = 20000;

  absl::Status Validate() const;
};

struct Segmentation {
  cv::Mat mask;  // CV_8UC1 of the image's size, 255 = object
  int mask_pixels = 0;
  std::vector<geometry::Vec3> points_camera;  // the mask's depth readings, back-projected
  geometry::Vec3 centroid_camera;
  bool refined_by_grabcut = false;  // false when GrabCut could not run and depth alone decided
};

absl::StatusOr<Segmentation> Segment(const cv::Mat& rgb, const Box& box, const CameraView& view,
                                     const SegmentationConfig& config);

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_SEGMENTATION_H_
