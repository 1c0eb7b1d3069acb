// Renders the simulated hand camera: ground, objects as boxes carrying their ArUco marker
// (DICT_4X4_250) on every side face and the top, occlusion by depth, and an aligned depth image in
// millimetres. Ray-cast per pixel, so depth and occlusion are exact. The simulator serves these
// images; tests reuse the renderer for scenes with known ground truth.
#ifndef LOSAE_SERVICES_SPOT_SIM_RENDER_RENDERER_H_
#define LOSAE_SERVICES_SPOT_SIM_RENDER_RENDERER_H_

#include <array>
#include <string>
#include <vector>

#include "opencv2/core.hpp"

namespace losae::sim {

struct Point3d {
  double x = 0;
  double y = 0;
  double z = 0;
};

// Pinhole model of the hand camera; Spot's gripper camera is 640×480 at about 60° horizontal FOV.
struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 552.0;
  double fy = 552.0;
  double cx = 320.0;
  double cy = 240.0;
};

// Camera pose in the map frame with OpenCV camera axes: x right, y down, z forward.
struct CameraPose {
  Point3d position;
  // Columns are the camera's x, y and z axes in map coordinates (map_R_camera, row-major).
  std::array<double, 9> rotation = {1, 0, 0, 0, 1, 0, 0, 0, 1};

  // Looking along yaw (radians, from the map's x axis towards y) and pitched down by `pitch`.
  static CameraPose FromYawPitch(Point3d position, double yaw, double pitch);
  // Looking from `position` at `target`.
  static CameraPose LookAt(Point3d position, Point3d target);

  Point3d axis(int column) const {
    return {rotation[static_cast<size_t>(column)], rotation[3 + static_cast<size_t>(column)],
            rotation[6 + static_cast<size_t>(column)]};
  }
  // A map point in camera coordinates, and back.
  Point3d ToCamera(const Point3d& map) const;
  Point3d ToMap(const Point3d& camera) const;
};

struct SceneBox {
  std::string label;
  // Centre of the box's bottom face (what a world file's object x, y, z give).
  Point3d base;
  double size = 0.3;  // edge length in metres
  int marker_id = -1;  // none: a plain box
};

struct RenderedView {
  cv::Mat rgb;       // CV_8UC3, RGB order
  cv::Mat depth_mm;  // CV_16UC1, 0 = no reading (sky, or beyond max range)
};

struct RenderOptions {
  double max_range_m = 10.0;
};

RenderedView Render(const std::vector<SceneBox>& boxes, const PinholeCamera& camera,
                    const CameraPose& pose, const RenderOptions& options = {});

// The box the ray through pixel (u, v) hits first: its index and distance along the ray, or -1.
int RayCastBox(const std::vector<SceneBox>& boxes, const PinholeCamera& camera,
               const CameraPose& pose, double u, double v, double* distance);

// Pixel of a map point (nullopt-like: returns false when behind the camera).
bool Project(const PinholeCamera& camera, const CameraPose& pose, const Point3d& map, double* u,
             double* v);

}  // namespace losae::sim

#endif  // LOSAE_SERVICES_SPOT_SIM_RENDER_RENDERER_H_
