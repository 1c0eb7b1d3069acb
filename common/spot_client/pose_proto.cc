#include "common/spot_client/pose_proto.h"

namespace losae::spot {

geometry::Se3 PoseFromProto(const bosdyn::api::SE3Pose& pose) {
  geometry::Quat q = {pose.rotation().w(), pose.rotation().x(), pose.rotation().y(),
                      pose.rotation().z()};
  if (q.w == 0 && q.x == 0 && q.y == 0 && q.z == 0) q.w = 1;
  return {{pose.position().x(), pose.position().y(), pose.position().z()}, geometry::Normalized(q)};
}

void PoseToProto(const geometry::Se3& pose, bosdyn::api::SE3Pose* out) {
  out->mutable_position()->set_x(pose.t.x);
  out->mutable_position()->set_y(pose.t.y);
  out->mutable_position()->set_z(pose.t.z);
  out->mutable_rotation()->set_w(pose.q.w);
  out->mutable_rotation()->set_x(pose.q.x);
  out->mutable_rotation()->set_y(pose.q.y);
  out->mutable_rotation()->set_z(pose.q.z);
}

}  // namespace losae::spot
