#include "services/perception/testing/rendered_scene.h"

#include <cmath>

namespace losae::perception::testing {

geometry::Se3 ToSe3(const sim::CameraPose& pose) {
  return geometry::Se3::FromMatrix({pose.position.x, pose.position.y, pose.position.z},
                                   pose.rotation);
}

CameraView Scene::Camera() const {
  CameraView view;
  view.intrinsics = {camera.fx, camera.fy, camera.cx, camera.cy};
  view.depth.values = this->view.depth_mm;
  view.depth.scale = 1000.0;
  view.map_T_camera = ToSe3(pose);
  return view;
}

SceneTruth Scene::Truth(int index, const Box* within) const {
  SceneTruth truth;
  truth.box_index = index;
  truth.mask = cv::Mat(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  double sx = 0, sy = 0, sz = 0;
  Box extent{1e18, 1e18, -1e18, -1e18};
  for (int r = 0; r < camera.height; ++r) {
    for (int c = 0; c < camera.width; ++c) {
      double distance = 0;
      if (sim::RayCastBox(boxes, camera, pose, c + 0.5, r + 0.5, &distance) != index) continue;
      truth.mask.at<uint8_t>(r, c) = 255;
      extent = {std::min(extent.x_min, c * 1.0), std::min(extent.y_min, r * 1.0),
                std::max(extent.x_max, c + 1.0), std::max(extent.y_max, r + 1.0)};
      if (within != nullptr && (c + 0.5 < within->x_min || c + 0.5 > within->x_max ||
                                r + 0.5 < within->y_min || r + 0.5 > within->y_max)) {
        continue;
      }
      // The hit point along the pixel's ray, in the camera frame.
      const double x = (c + 0.5 - camera.cx) / camera.fx, y = (r + 0.5 - camera.cy) / camera.fy;
      const double z = distance / std::sqrt(x * x + y * y + 1);
      sx += x * z;
      sy += y * z;
      sz += z;
      ++truth.visible_pixels;
    }
  }
  truth.box = extent;
  if (truth.visible_pixels > 0) {
    const double n = truth.visible_pixels;
    truth.surface_camera = {sx / n, sy / n, sz / n};
    truth.surface_map = ToSe3(pose).Apply(truth.surface_camera);
  }
  return truth;
}

Scene RenderScene(std::vector<sim::SceneBox> boxes, const sim::CameraPose& pose,
                  const sim::PinholeCamera& camera) {
  Scene scene{std::move(boxes), camera, pose, {}};
  scene.view = sim::Render(scene.boxes, camera, pose);
  return scene;
}

void CorruptDepth(cv::Mat* depth_mm, double hole_fraction, double sigma_base_m,
                  double sigma_fraction, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> normal(0, 1);
  for (int r = 0; r < depth_mm->rows; ++r) {
    auto* d = depth_mm->ptr<uint16_t>(r);
    for (int c = 0; c < depth_mm->cols; ++c) {
      if (d[c] == 0) continue;
      if (unit(rng) < hole_fraction) {
        d[c] = 0;
        continue;
      }
      const double metres = d[c] / 1000.0;
      const double noisy = metres + normal(rng) * (sigma_base_m + sigma_fraction * metres);
      d[c] = static_cast<uint16_t>(std::clamp(std::lround(noisy * 1000), 1L, 65535L));
    }
  }
}

sim::CameraPose CameraFacing(const sim::Point3d& base, double size, double range, double azimuth,
                             double height) {
  const sim::Point3d centre = {base.x, base.y, base.z + size / 2};
  const double horizontal =
      std::sqrt(std::max(0.01, range * range - (height - centre.z) * (height - centre.z)));
  const sim::Point3d eye = {centre.x + horizontal * std::cos(azimuth),
                            centre.y + horizontal * std::sin(azimuth), height};
  return sim::CameraPose::LookAt(eye, centre);
}

}  // namespace losae::perception::testing
