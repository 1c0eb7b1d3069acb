// A parallel-jaw grasp from an object's point cloud (the paper used GPD). Principal axes of the
// cloud, seen from above (the horizontal plane) and from the side (the view direction), give four
// candidates: a top grasp across the short or the long horizontal axis, a side grasp across the
// horizontal or the vertical. The narrowest that fits inside the opening wins, top grasps slightly
// preferred (they keep the arm clear of the ground).
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_GRASP_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_GRASP_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/geometry/se3.h"
#include "opencv2/core.hpp"
#include "services/perception/core/types.h"

namespace losae::perception {

struct GripperConfig {
  // Spot's gripper opens to about 175 mm.
  double max_opening_m = 0.175;
  // Kept free on each side of the object inside the open jaws.
  double clearance_m = 0.005;
  // Thinner than this is not something the jaws can hold reliably.
  double min_width_m = 0.003;
  int min_points = 50;
  // Width of an axis: the range between these percentiles of the points along it (outliers
  // trimmed).
  double trim_percentile = 2.0;
  // Quality factor of side grasps relative to top grasps.
  double side_factor = 0.85;

  absl::Status Validate() const;
};

struct GraspCandidate {
  std::string approach;         // "top" or "side"
  geometry::Vec3 approach_dir;  // unit; the direction the gripper moves in
  geometry::Vec3 closing_dir;   // unit; the jaws close along it
  double width = 0;
  double quality = 0;
  bool feasible = false;
};

struct GraspResult {
  bool found = false;
  std::string rejection_reason;
  geometry::Vec3 centre;
  GraspCandidate best;
  std::vector<GraspCandidate> candidates;  // all four, for the caller's logs
};

// Points in any frame; `up` points against gravity and `view` from the camera to the object, both
// in that frame.
GraspResult ProposeGrasp(const std::vector<geometry::Vec3>& points, const geometry::Vec3& up,
                         const geometry::Vec3& view, const GripperConfig& config);

// The gripper's pose for a grasp: x along the approach, y along the closing axis, z = x × y.
geometry::Se3 GraspPose(const GraspResult& grasp);

// The pixel to hand to PickObjectInImage: the grasp centre's projection, moved onto the nearest
// mask pixel when it falls off the object (a hollow or a thin part).
cv::Point2d GraspPixel(const geometry::Vec3& centre_camera, const Intrinsics& intrinsics,
                       const cv::Mat& mask);

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_GRASP_H_
