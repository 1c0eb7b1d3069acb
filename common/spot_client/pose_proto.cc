#include "common/spot_client/pose_proto.h"

#include "absl/strings/str_cat.h"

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

absl::StatusOr<geometry::Se3> FrameTreeTransform(const bosdyn::api::FrameTreeSnapshot& tree,
                                                 const std::string& a, const std::string& b) {
  // root_T_frame, and the root's name.
  auto to_root = [&](const std::string& frame,
                     std::string* root) -> absl::StatusOr<geometry::Se3> {
    geometry::Se3 root_T_frame;
    std::string current = frame;
    for (int depth = 0; depth < 64; ++depth) {
      auto it = tree.child_to_parent_edge_map().find(current);
      if (it == tree.child_to_parent_edge_map().end()) {
        return absl::NotFoundError(absl::StrCat("frame \"", current, "\" is not in the snapshot"));
      }
      if (it->second.parent_frame_name().empty()) {
        *root = current;
        return root_T_frame;
      }
      root_T_frame = PoseFromProto(it->second.parent_tform_child()) * root_T_frame;
      current = it->second.parent_frame_name();
    }
    return absl::DataLossError("frame tree has a cycle");
  };
  std::string root_of_a, root_of_b;
  absl::StatusOr<geometry::Se3> root_T_a = to_root(a, &root_of_a);
  if (!root_T_a.ok()) return root_T_a.status();
  absl::StatusOr<geometry::Se3> root_T_b = to_root(b, &root_of_b);
  if (!root_T_b.ok()) return root_T_b.status();
  // Two trees in one snapshot relate nothing to each other.
  if (root_of_a != root_of_b) {
    return absl::DataLossError(absl::StrCat("frames \"", a, "\" and \"", b,
                                            "\" are in different trees (roots \"", root_of_a,
                                            "\" and \"", root_of_b, "\")"));
  }
  return root_T_a->Inverse() * *root_T_b;
}

}  // namespace losae::spot
