// A stop's scan executed with the robot and perception: the look plan (common/search's
// PlanLooks, SideViewpoints) walked view by view, each frame detected while the next is taken.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_STOP_SCAN_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_STOP_SCAN_H_

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "common/geometry/se3.h"
#include "common/search/confirmation.h"
#include "common/search/look_plan.h"
#include "losae/v1/orchestrator.pb.h"
#include "losae/v1/perception.pb.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/memory_update.h"
#include "services/orchestrator/core/robot_session.h"

namespace losae::orchestrator {

struct ScanRequest {
  std::string target_label;
  double min_confidence = 0.8;
  int crop_jpeg_max_bytes = 0;
  search::LookGeometry looks;
  // The remembered objects at the stop.
  std::vector<geometry::Vec3> objects;
  bool from_waypoint = true;  // look at them from where the robot stands
  bool side_views = false;    // and from beside them (all, or those of these positions)
  std::vector<geometry::Vec3> side_view_objects;
  bool look_around = false;   // and all round (search::PlanLookAround)
  // Every remembered object's position: what a look round sees that is none of these was moved
  // there, and is looked at from beside too.
  std::vector<geometry::Vec3> remembered;
  // Target candidates a second look did not confirm: a detection there is not the target.
  std::vector<geometry::Vec3> rejected;
  search::ConfirmationConfig confirmation;
  // Every frame reads every label and tells the memory what it showed and what it should have
  // (ScanOutcome::observations), against these remembered objects.
  bool observe_memory = false;
  std::vector<RememberedPlace> memory;
  VisibilityConfig visibility;
};

struct ScanOutcome {
  // The target's detection, with its map position, when seen; and the frame it was seen in.
  std::optional<v1::Detection> found;
  v1::DetectRequest found_view;
  // Set when a motion or look failed because the robot cannot move any more.
  absl::Status robot_stopped;
  // Frames were sent and perception answered none of them.
  bool perception_unanswered = false;
  // The views the camera was aimed for (or tried to be), the images taken, the images read.
  int views = 0;
  int images = 0;
  int images_read = 0;
  // The last aim or capture that failed (the scan went on without that view).
  absl::Status view_error;
  // What the frames read showed and what they should have (ScanRequest::observe_memory).
  StopObservations observations;
};

// One frame read by perception, into `observations`: its geometry (pose, intrinsics, depth) and
// its positioned detections, against the remembered objects it may have shown.
void ObserveFrame(const v1::DetectRequest& frame, const v1::DetectResponse& detected,
                  const std::vector<RememberedPlace>& remembered, StopObservations* observations);

// The failure reason of an episode the robot cannot go on with, or nullopt when it can: it cannot
// move, or GraphNav no longer knows where it is (no stop can be reached or looked at).
std::optional<std::string> RobotStopReason(const absl::Status& status);

struct ConfirmOutcome {
  // The detection of the second look, when it saw the target where the candidate was, and its
  // frame.
  std::optional<v1::Detection> confirmed;
  v1::DetectRequest view;
  // Set when a motion or look failed because the robot cannot move any more.
  absl::Status robot_stopped;
  // Why it was not confirmed, for the episode's events.
  std::string why_not;
  // Frames of the second look perception read: none, and nothing could be checked.
  int frames_read = 0;
};

// Looks at `candidate` (seen in `first_view`) again from search::ConfirmationViewpoint: walks
// there, aims at it, and reads up to `frames` frames for the target's label.
ConfirmOutcome ConfirmDetection(RobotSession& robot, PerceptionClient& perception,
                                const ScanRequest& request, const v1::Detection& candidate,
                                const v1::DetectRequest& first_view,
                                const std::atomic<bool>& cancelled);

// Scans the stop the robot stands at. The stop's record gets each detection (without its
// picture) and, when a view was lost, why.
ScanOutcome ScanStop(RobotSession& robot, PerceptionClient& perception, const ScanRequest& request,
                     const std::atomic<bool>& cancelled, v1::StopResult* record);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_STOP_SCAN_H_
