// geometry::Se3 ↔ losae.v1.Pose, for the services that exchange poses in the project's own schema.
#ifndef LOSAE_COMMON_GEOMETRY_POSE_V1_H_
#define LOSAE_COMMON_GEOMETRY_POSE_V1_H_

#include "absl/strings/string_view.h"
#include "common/geometry/se3.h"
#include "losae/v1/types.pb.h"

namespace losae::geometry {

void PoseToV1(const Se3& pose, absl::string_view frame, v1::Pose* out);
void PointToV1(const Vec3& point, v1::Point3* out);
// An unset (all-zero) rotation is the identity; the quaternion is normalised.
Se3 PoseFromV1(const v1::Pose& pose);

}  // namespace losae::geometry

#endif  // LOSAE_COMMON_GEOMETRY_POSE_V1_H_
