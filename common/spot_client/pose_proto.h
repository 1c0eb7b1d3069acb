// bosdyn.api.SE3Pose ↔ geometry::Se3, shared by the Spot client and the simulator.
#ifndef LOSAE_COMMON_SPOT_CLIENT_POSE_PROTO_H_
#define LOSAE_COMMON_SPOT_CLIENT_POSE_PROTO_H_

#include "bosdyn/api/geometry.pb.h"
#include "common/geometry/se3.h"

namespace losae::spot {

// An unset rotation (all zeros) is the identity, as on the robot.
geometry::Se3 PoseFromProto(const bosdyn::api::SE3Pose& pose);
void PoseToProto(const geometry::Se3& pose, bosdyn::api::SE3Pose* out);

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_POSE_PROTO_H_
