#include "services/orchestrator/core/target_grasp.h"

#include "absl/strings/str_cat.h"

namespace losae::orchestrator {

GraspOutcome GraspTarget(RobotSession& robot, PerceptionClient& perception,
                         const GraspRequest& request) {
  GraspOutcome out;
  // Close up, with the hand drawn back; then from above (the detection's position may be on the
  // top face, which the drawn-back hand sees edge-on).
  absl::StatusOr<v1::DetectRequest> view = absl::UnavailableError("no view");
  absl::StatusOr<v1::DetectResponse> again = absl::UnavailableError("no view");
  for (bool close : {true, false}) {
    view = robot.LookAt(request.position, 0, close).ok()
               ? robot.Capture()
               : absl::StatusOr<v1::DetectRequest>(request.seen_in);
    again = view.ok() ? [&] {
      v1::DetectRequest r = *view;
      r.add_labels(request.target_label);
      r.set_min_confidence(0.5);  // close up and maybe skewed: the target is known to be here
      r.set_crop_jpeg_max_bytes(request.crop_jpeg_max_bytes);
      return perception.Detect(r);
    }() : absl::StatusOr<v1::DetectResponse>(view.status());
    if (again.ok() && again->detections_size() > 0) break;
  }
  if (!again.ok() || again->detections_size() == 0) {
    out.note = "no grasp: the target was not seen close up";
    return out;
  }
  v1::SegmentAndGraspRequest g;
  *g.mutable_image() = view->image();
  *g.mutable_depth() = view->depth();
  *g.mutable_intrinsics() = view->intrinsics();
  *g.mutable_camera_pose() = view->camera_pose();
  *g.mutable_box() = again->detections(0).box();
  absl::StatusOr<v1::SegmentAndGraspResponse> grasp = perception.SegmentAndGrasp(g);
  if (!grasp.ok() || !grasp->grasp_found()) {
    out.note = absl::StrCat("no grasp: ", grasp.ok() ? grasp->rejection_reason()
                                                     : std::string(grasp.status().message()));
    return out;
  }
  const absl::Status picked = robot.Grasp(grasp->grasp().pixel_x(), grasp->grasp().pixel_y());
  out.robot_error = picked;
  out.grasped = picked.ok();
  out.note = picked.ok() ? "grasped" : absl::StrCat("the grasp failed: ", picked.message());
  if (!picked.ok()) out.failed_grasp_image = again->detections(0).crop_jpeg();
  return out;
}

}  // namespace losae::orchestrator
