#include "services/spot_sim/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "opencv2/aruco.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::sim {
namespace {

Point3d Sub(const Point3d& a, const Point3d& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double Dot(const Point3d& a, const Point3d& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Point3d Cross(const Point3d& a, const Point3d& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Point3d Normalized(const Point3d& a) {
  const double n = std::sqrt(Dot(a, a));
  return n > 0 ? Point3d{a.x / n, a.y / n, a.z / n} : a;
}

CameraPose FromAxes(Point3d position, Point3d x, Point3d y, Point3d z) {
  CameraPose pose;
  pose.position = position;
  pose.rotation = {x.x, y.x, z.x, x.y, y.y, z.y, x.z, y.z, z.z};
  return pose;
}

// The marker image (with its one-bit black border) of an id, cached: markers are drawn once.
const cv::Mat& Marker(int id) {
  static std::mutex mu;
  static std::map<int, cv::Mat>* cache = new std::map<int, cv::Mat>();
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache->find(id);
  if (it != cache->end()) return it->second;
  cv::Mat marker;
  cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_250);
  cv::aruco::drawMarker(dictionary, id, 120, marker, 1);
  return cache->emplace(id, marker).first->second;
}

// The face texture at (u, v) in [0, 1]²: white, with the marker in the middle 70 %.
uint8_t FaceShade(int marker_id, double u, double v) {
  constexpr double kMargin = 0.15;
  if (marker_id < 0 || u < kMargin || u > 1 - kMargin || v < kMargin || v > 1 - kMargin) return 235;
  const cv::Mat& marker = Marker(marker_id);
  const int col = std::clamp(static_cast<int>((u - kMargin) / (1 - 2 * kMargin) * marker.cols), 0,
                             marker.cols - 1);
  const int row = std::clamp(static_cast<int>((v - kMargin) / (1 - 2 * kMargin) * marker.rows), 0,
                             marker.rows - 1);
  return marker.at<uint8_t>(row, col) > 127 ? 235 : 20;
}

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  uint8_t shade = 0;
  bool ground = false;
  double light = 1.0;
};

// Ray–box intersection (slab method) with the texture coordinate of the face that was hit.
void IntersectBox(const SceneBox& box, const Point3d& origin, const Point3d& dir, Hit* hit) {
  const double h = box.size / 2;
  const double lo[3] = {box.base.x - h, box.base.y - h, box.base.z};
  const double hi[3] = {box.base.x + h, box.base.y + h, box.base.z + box.size};
  const double o[3] = {origin.x, origin.y, origin.z};
  const double d[3] = {dir.x, dir.y, dir.z};
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int axis = -1;
  bool from_high = false;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < lo[k] || o[k] > hi[k]) return;
      continue;
    }
    double t1 = (lo[k] - o[k]) / d[k];
    double t2 = (hi[k] - o[k]) / d[k];
    bool high = false;
    if (t1 > t2) {
      std::swap(t1, t2);
      high = true;
    }
    if (t1 > t_near) {
      t_near = t1;
      axis = k;
      from_high = high;
    }
    t_far = std::min(t_far, t2);
  }
  if (axis < 0 || t_near > t_far || t_near <= 1e-6 || t_near >= hit->t) return;
  const Point3d p = {o[0] + t_near * d[0], o[1] + t_near * d[1], o[2] + t_near * d[2]};
  // Face coordinates as a viewer outside the face sees them: u to the right, v down.
  double u = 0.5, v = 0.5;
  const double top = hi[2];
  switch (axis) {
    case 0:
      u = from_high ? (p.y - lo[1]) / box.size : (hi[1] - p.y) / box.size;
      v = (top - p.z) / box.size;
      break;
    case 1:
      u = from_high ? (hi[0] - p.x) / box.size : (p.x - lo[0]) / box.size;
      v = (top - p.z) / box.size;
      break;
    case 2:
      if (!from_high) {  // the bottom face
        u = v = 0;
      } else {
        u = (p.x - lo[0]) / box.size;
        v = (hi[1] - p.y) / box.size;
      }
      break;
  }
  hit->t = t_near;
  hit->ground = false;
  hit->shade = FaceShade(axis == 2 && !from_high ? -1 : box.marker_id, u, v);
  // A little shading per face keeps box edges visible.
  hit->light = axis == 2 ? 1.0 : axis == 0 ? 0.92 : 0.85;
}

}  // namespace

CameraPose CameraPose::FromYawPitch(Point3d position, double yaw, double pitch) {
  const Point3d z = {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                     -std::sin(pitch)};
  const Point3d x = {std::sin(yaw), -std::cos(yaw), 0};
  return FromAxes(position, x, Cross(z, x), z);
}

CameraPose CameraPose::LookAt(Point3d position, Point3d target) {
  const Point3d z = Normalized(Sub(target, position));
  Point3d x = Cross(z, {0, 0, 1});  // right of the view, level with the ground
  if (Dot(x, x) < 1e-12) x = {0, -1, 0};
  x = Normalized(x);
  return FromAxes(position, x, Cross(z, x), z);
}

Point3d CameraPose::ToCamera(const Point3d& map) const {
  const Point3d d = Sub(map, position);
  return {Dot(axis(0), d), Dot(axis(1), d), Dot(axis(2), d)};
}

Point3d CameraPose::ToMap(const Point3d& camera) const {
  const Point3d x = axis(0), y = axis(1), z = axis(2);
  return {position.x + x.x * camera.x + y.x * camera.y + z.x * camera.z,
          position.y + x.y * camera.x + y.y * camera.y + z.y * camera.z,
          position.z + x.z * camera.x + y.z * camera.y + z.z * camera.z};
}

int RayCastBox(const std::vector<SceneBox>& boxes, const PinholeCamera& camera,
               const CameraPose& pose, double u, double v, double* distance) {
  const Point3d ray_camera = {(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0};
  const Point3d dir = Sub(pose.ToMap(ray_camera), pose.position);
  Hit hit;
  int index = -1;
  for (size_t i = 0; i < boxes.size(); ++i) {
    const double before = hit.t;
    IntersectBox(boxes[i], pose.position, dir, &hit);
    if (hit.t < before) index = static_cast<int>(i);
  }
  if (dir.z < -1e-9 && -pose.position.z / dir.z < hit.t) index = -1;  // the ground is nearer
  if (distance != nullptr) *distance = index < 0 ? 0 : hit.t * std::sqrt(Dot(dir, dir));
  return index;
}

bool Project(const PinholeCamera& camera, const CameraPose& pose, const Point3d& map, double* u,
             double* v) {
  const Point3d c = pose.ToCamera(map);
  if (c.z <= 1e-6) return false;
  *u = camera.fx * c.x / c.z + camera.cx;
  *v = camera.fy * c.y / c.z + camera.cy;
  return true;
}

RenderedView Render(const std::vector<SceneBox>& boxes, const PinholeCamera& camera,
                    const CameraPose& pose, const RenderOptions& options) {
  RenderedView view;
  view.rgb.create(camera.height, camera.width, CV_8UC3);
  view.depth_mm.create(camera.height, camera.width, CV_16UC1);
  const Point3d forward = pose.axis(2);
  // Only boxes in front of the camera and within range can be seen.
  std::vector<const SceneBox*> visible;
  for (const SceneBox& box : boxes) {
    const Point3d centre = {box.base.x, box.base.y, box.base.z + box.size / 2};
    const Point3d c = pose.ToCamera(centre);
    if (c.z > -box.size && Dot(Sub(centre, pose.position), Sub(centre, pose.position)) <
                               std::pow(options.max_range_m + box.size, 2)) {
      visible.push_back(&box);
    }
  }
  // A pixel's ray can only hit a box whose projected corners surround the pixel's centre, so each
  // pixel tests the few boxes whose screen rectangle holds it, not every box in front.
  struct ScreenRect {
    int col0, col1, row0, row1;
    const SceneBox* box;
  };
  std::vector<ScreenRect> rects;
  for (const SceneBox* box : visible) {
    ScreenRect r = {0, camera.width - 1, 0, camera.height - 1, box};
    const double h = box->size / 2;
    double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min;
    double v_min = u_min, v_max = -u_min;
    bool behind = false;
    for (int corner = 0; corner < 8 && !behind; ++corner) {
      const Point3d map = {box->base.x + ((corner & 1) ? h : -h),
                           box->base.y + ((corner & 2) ? h : -h),
                           box->base.z + ((corner & 4) ? box->size : 0.0)};
      double u = 0, v = 0;
      if (!Project(camera, pose, map, &u, &v)) {
        behind = true;  // a corner behind the camera: the box may cover any part of the image
        break;
      }
      u_min = std::min(u_min, u);
      u_max = std::max(u_max, u);
      v_min = std::min(v_min, v);
      v_max = std::max(v_max, v);
    }
    if (!behind) {
      // Pixel centres are at col + 0.5; one pixel of margin for rounding at the silhouette.
      r.col0 = std::max(r.col0, static_cast<int>(std::floor(u_min - 0.5)) - 1);
      r.col1 = std::min(r.col1, static_cast<int>(std::ceil(u_max - 0.5)) + 1);
      r.row0 = std::max(r.row0, static_cast<int>(std::floor(v_min - 0.5)) - 1);
      r.row1 = std::min(r.row1, static_cast<int>(std::ceil(v_max - 0.5)) + 1);
      if (r.col0 > r.col1 || r.row0 > r.row1) continue;
    }
    rects.push_back(r);
  }
  std::vector<const ScreenRect*> in_row;
  for (int row = 0; row < camera.height; ++row) {
    auto* rgb = view.rgb.ptr<cv::Vec3b>(row);
    auto* depth = view.depth_mm.ptr<uint16_t>(row);
    in_row.clear();
    for (const ScreenRect& r : rects) {
      if (row >= r.row0 && row <= r.row1) in_row.push_back(&r);
    }
    for (int col = 0; col < camera.width; ++col) {
      const Point3d ray_camera = {(col + 0.5 - camera.cx) / camera.fx,
                                  (row + 0.5 - camera.cy) / camera.fy, 1.0};
      const Point3d dir = Sub(pose.ToMap(ray_camera), pose.position);
      Hit hit;
      if (dir.z < -1e-9) {  // the ground plane z = 0
        const double t = -pose.position.z / dir.z;
        if (t > 0) {
          hit.t = t;
          hit.ground = true;
        }
      }
      for (const ScreenRect* r : in_row) {
        if (col >= r->col0 && col <= r->col1) IntersectBox(*r->box, pose.position, dir, &hit);
      }
      // Depth along the optical axis; the ray's camera z component is 1 per unit of t.
      const double z_metres = hit.t * Dot(dir, forward);
      if (!std::isfinite(hit.t) || z_metres > options.max_range_m) {
        rgb[col] = cv::Vec3b(150, 190, 230);  // sky
        depth[col] = 0;
        continue;
      }
      depth[col] = static_cast<uint16_t>(std::clamp(std::lround(z_metres * 1000.0), 1L, 65535L));
      if (hit.ground) {
        const double gx = pose.position.x + hit.t * dir.x;
        const double gy = pose.position.y + hit.t * dir.y;
        // Soil with a faint 1 m checker, so the ground has texture but no marker-like corners.
        const bool alt =
            (static_cast<long>(std::floor(gx)) + static_cast<long>(std::floor(gy))) % 2;
        rgb[col] = alt ? cv::Vec3b(118, 104, 80) : cv::Vec3b(108, 96, 74);
      } else {
        const uint8_t s = static_cast<uint8_t>(std::clamp(hit.shade * hit.light, 0.0, 255.0));
        rgb[col] = cv::Vec3b(s, s, s);
      }
    }
  }
  return view;
}

}  // namespace losae::sim
