#include "common/geometry/pose_v1.h"

#include <string>

namespace losae::geometry {

void PointToV1(const Vec3& point, v1::Point3* out) {
  out->set_x(point.x);
  out->set_y(point.y);
  out->set_z(point.z);
}

void PoseToV1(const Se3& pose, absl::string_view frame, v1::Pose* out) {
  PointToV1(pose.t, out->mutable_position());
  out->mutable_rotation()->set_w(pose.q.w);
  out->mutable_rotation()->set_x(pose.q.x);
  out->mutable_rotation()->set_y(pose.q.y);
  out->mutable_rotation()->set_z(pose.q.z);
  out->set_frame(std::string(frame));
}

Se3 PoseFromV1(const v1::Pose& pose) {
  Quat q = {pose.rotation().w(), pose.rotation().x(), pose.rotation().y(), pose.rotation().z()};
  if (q.w == 0 && q.x == 0 && q.y == 0 && q.z == 0) q.w = 1;
  return {{pose.position().x(), pose.position().y(), pose.position().z()}, Normalized(q)};
}

}  // namespace losae::geometry
