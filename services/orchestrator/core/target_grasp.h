// The grasp of a found target: a close look (then one from above), perception's segmentation and
// grasp point, and the robot's pick at that pixel. A failed grasp does not fail the search.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_TARGET_GRASP_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_TARGET_GRASP_H_

#include <string>

#include "absl/status/status.h"
#include "common/geometry/se3.h"
#include "losae/v1/perception.pb.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/robot_session.h"

namespace losae::orchestrator {

struct GraspRequest {
  std::string target_label;
  geometry::Vec3 position;     // map frame
  v1::DetectRequest seen_in;   // the frame the target was found in (when a close look fails)
  int crop_jpeg_max_bytes = 0;
};

struct GraspOutcome {
  bool grasped = false;
  std::string note;  // "grasped", "the grasp failed: ...", "no grasp: ..."
  // What the robot saw just before a failed pick: for the worker to judge it.
  std::string failed_grasp_image;
  // The pick's error when the robot cannot move any more.
  absl::Status robot_error;
};

GraspOutcome GraspTarget(RobotSession& robot, PerceptionClient& perception,
                         const GraspRequest& request);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_TARGET_GRASP_H_
