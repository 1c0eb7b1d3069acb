// bosdyn.api.SE3Pose ↔ geometry::Se3, shared by the Spot client and the simulator.
#ifndef LOSAE_COMMON_SPOT_CLIENT_POSE_PROTO_H_
#define LOSAE_COMMON_SPOT_CLIENT_POSE_PROTO_H_

#include <string>

#include "absl/status/statusor.h"
#include "bosdyn/api/geometry.pb.h"
#include "common/geometry/se3.h"

namespace losae::spot {

// An unset rotation (all zeros) is the identity, as on the robot.
geometry::Se3 PoseFromProto(const bosdyn::api::SE3Pose& pose);
void PoseToProto(const geometry::Se3& pose, bosdyn::api::SE3Pose* out);

// a_T_b from a frame tree snapshot (frames linked to their parents up to the root).
absl::StatusOr<geometry::Se3> FrameTreeTransform(const bosdyn::api::FrameTreeSnapshot& tree,
                                                 const std::string& a, const std::string& b);

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_POSE_PROTO_H_
