// Rendered scenes with exact ground truth for the perception tests and benchmark: the simulator's
// renderer draws tagged boxes, and ray casting gives each object's true pixels and visible surface.
#ifndef LOSAE_SERVICES_PERCEPTION_TESTING_RENDERED_SCENE_H_
#define LOSAE_SERVICES_PERCEPTION_TESTING_RENDERED_SCENE_H_

#include <cstdint>
#include <random>
#include <vector>

#include "common/geometry/se3.h"
#include "opencv2/core.hpp"
#include "services/perception/core/types.h"
#include "services/spot_sim/render/renderer.h"

namespace losae::perception::testing {

struct SceneTruth {
  int box_index = -1;
  cv::Mat mask;                   // the object's visible pixels
  Box box;                        // their bounding box
  geometry::Vec3 surface_camera;  // centroid of the visible surface, camera frame
  geometry::Vec3 surface_map;
  int visible_pixels = 0;
};

struct Scene {
  std::vector<sim::SceneBox> boxes;
  sim::PinholeCamera camera;
  sim::CameraPose pose;
  sim::RenderedView view;

  CameraView Camera() const;  // intrinsics, depth (mm) and map_T_camera for the core
  // Ground truth of box `index`, restricted to the pixels inside `within` when it is given.
  SceneTruth Truth(int index, const Box* within = nullptr) const;
};

Scene RenderScene(std::vector<sim::SceneBox> boxes, const sim::CameraPose& pose,
                  const sim::PinholeCamera& camera = {});

// Realistic depth: Gaussian noise of sigma = base + fraction × depth, and a share of holes.
void CorruptDepth(cv::Mat* depth_mm, double hole_fraction, double sigma_base_m,
                  double sigma_fraction, uint64_t seed);

// A camera about `range` metres from a box at `base` (bottom centre), at height `height`, looking
// at the box's centre from the map direction `azimuth` (radians).
sim::CameraPose CameraFacing(const sim::Point3d& base, double size, double range, double azimuth,
                             double height);

geometry::Se3 ToSe3(const sim::CameraPose& pose);

}  // namespace losae::perception::testing

#endif  // LOSAE_SERVICES_PERCEPTION_TESTING_RENDERED_SCENE_H_
