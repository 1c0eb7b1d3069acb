#include "services/perception/service/perception_requests.h"

#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/geometry/pose_v1.h"

namespace losae::perception {
namespace {

absl::StatusOr<ImageFormat> FormatFromProto(v1::ImageFormat format) {
  switch (format) {
    case v1::IMAGE_FORMAT_JPEG:
      return ImageFormat::kJpeg;
    case v1::IMAGE_FORMAT_PNG:
      return ImageFormat::kPng;
    case v1::IMAGE_FORMAT_RAW_RGB_U8:
      return ImageFormat::kRawRgb;
    default:
      return absl::InvalidArgumentError("image.format must be JPEG, PNG or RAW_RGB_U8");
  }
}

absl::StatusOr<geometry::Se3> PoseFromProto(const v1::Pose& pose) {
  const v1::Point3& p = pose.position();
  const v1::Quaternion& q = pose.rotation();
  for (double v : {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}) {
    if (!std::isfinite(v)) return absl::InvalidArgumentError("camera_pose: non-finite value");
  }
  const double norm = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  if (norm < 1e-9)
    return absl::InvalidArgumentError("camera_pose: the rotation quaternion is zero");
  return geometry::PoseFromV1(pose);
}

Box BoxFromProto(const v1::BoundingBox& box) {
  return {box.x_min(), box.y_min(), box.x_max(), box.y_max()};
}

void BoxToProto(const Box& box, v1::BoundingBox* out) {
  out->set_x_min(box.x_min);
  out->set_y_min(box.y_min);
  out->set_x_max(box.x_max);
  out->set_y_max(box.y_max);
}

}  // namespace

absl::Status PerceptionConfig::Validate() const {
  if (max_image_pixels < 1 || max_image_pixels > int64_t{kMaxImageSide} * kMaxImageSide) {
    return absl::InvalidArgumentError(absl::StrCat("max_image_pixels must be within 1..",
                                                   int64_t{kMaxImageSide} * kMaxImageSide));
  }
  if (max_concurrent_requests < 1)
    return absl::InvalidArgumentError("max_concurrent_requests must be at least 1");
  if (overload_wait < absl::ZeroDuration())
    return absl::InvalidArgumentError("overload_wait must not be negative");
  if (absl::Status s = localization.Validate(); !s.ok()) return s;
  if (absl::Status s = segmentation.Validate(); !s.ok()) return s;
  return gripper.Validate();
}

absl::StatusOr<DecodedView> DecodeView(const v1::Image& image, const v1::DepthImage* depth,
                                       const v1::CameraIntrinsics* intrinsics,
                                       const v1::Pose* camera_pose, int64_t max_pixels) {
  absl::StatusOr<ImageFormat> format = FormatFromProto(image.format());
  if (!format.ok()) return format.status();
  DecodedView view;
  absl::StatusOr<cv::Mat> rgb =
      DecodeImage(image.data(), *format, image.rows(), image.cols(), max_pixels);
  if (!rgb.ok()) return rgb.status();
  view.rgb = *std::move(rgb);
  const bool has_depth = depth != nullptr && !depth->data().empty();
  if (!has_depth) {
    if (camera_pose != nullptr) {
      absl::StatusOr<geometry::Se3> pose = PoseFromProto(*camera_pose);
      if (!pose.ok()) return pose.status();
    }
    return view;
  }
  if (intrinsics == nullptr)
    return absl::InvalidArgumentError("depth was given without intrinsics");
  absl::StatusOr<DepthImage> decoded_depth =
      DecodeDepth(depth->data(), depth->rows(), depth->cols(), depth->depth_scale());
  if (!decoded_depth.ok()) return decoded_depth.status();
  if (decoded_depth->values.size() != view.rgb.size()) {
    return absl::InvalidArgumentError(absl::StrCat("depth is ", depth->cols(), "×", depth->rows(),
                                                   " but the image is ", view.rgb.cols, "×",
                                                   view.rgb.rows, "; they must be aligned"));
  }
  CameraView camera;
  camera.depth = *std::move(decoded_depth);
  camera.intrinsics = {intrinsics->fx(), intrinsics->fy(), intrinsics->cx(), intrinsics->cy()};
  if (absl::Status s = camera.intrinsics.Validate(); !s.ok()) return s;
  if ((intrinsics->width() != 0 && intrinsics->width() != view.rgb.cols) ||
      (intrinsics->height() != 0 && intrinsics->height() != view.rgb.rows)) {
    return absl::InvalidArgumentError(absl::StrCat("intrinsics are for ", intrinsics->width(), "×",
                                                   intrinsics->height(), " but the image is ",
                                                   view.rgb.cols, "×", view.rgb.rows));
  }
  if (camera_pose != nullptr) {
    absl::StatusOr<geometry::Se3> pose = PoseFromProto(*camera_pose);
    if (!pose.ok()) return pose.status();
    camera.map_T_camera = *pose;
  }
  view.camera = std::move(camera);
  return view;
}

absl::Status HandleDetect(const Detector& detector, const PerceptionConfig& config,
                          const v1::DetectRequest& request, v1::DetectResponse* response) {
  if (request.crop_jpeg_max_bytes() < 0 || request.crop_jpeg_max_bytes() > (1 << 20)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "crop_jpeg_max_bytes must be within 0..1048576, got ", request.crop_jpeg_max_bytes()));
  }
  double min_confidence = detector.default_min_confidence();
  if (request.has_min_confidence()) {
    min_confidence = request.min_confidence();
    if (!(min_confidence >= 0 && min_confidence <= 1)) {
      return absl::InvalidArgumentError(
          absl::StrCat("min_confidence must be in [0, 1], got ", min_confidence));
    }
  }
  absl::StatusOr<DecodedView> view = DecodeView(
      request.image(), request.has_depth() ? &request.depth() : nullptr,
      request.has_intrinsics() ? &request.intrinsics() : nullptr,
      request.has_camera_pose() ? &request.camera_pose() : nullptr, config.max_image_pixels);
  if (!view.ok()) return view.status();
  const absl::Time start = absl::Now();
  absl::StatusOr<std::vector<Detection>> detections = detector.Detect(view->rgb, min_confidence);
  if (!detections.ok()) return detections.status();
  const std::set<std::string> wanted(request.labels().begin(), request.labels().end());
  const std::set<std::string> context_labels(request.context_jpeg_labels().begin(),
                                             request.context_jpeg_labels().end());
  for (const Detection& d : *detections) {
    if (!wanted.empty() && wanted.count(d.label) == 0) continue;
    v1::Detection* out = response->add_detections();
    out->set_label(d.label);
    out->set_confidence(d.confidence);
    BoxToProto(d.box, out->mutable_box());
    out->set_marker_id(d.marker_id);
    if (request.crop_jpeg_max_bytes() > 0) {
      absl::StatusOr<std::string> crop =
          JpegCrop(view->rgb, d.box, static_cast<size_t>(request.crop_jpeg_max_bytes()));
      // A budget too small for any picture leaves the detection without one.
      if (crop.ok()) out->set_crop_jpeg(*std::move(crop));
      if (context_labels.count(d.label)) {
        absl::StatusOr<std::string> context = JpegInContext(
            view->rgb, d.box, static_cast<size_t>(request.crop_jpeg_max_bytes()));
        if (context.ok()) out->set_context_jpeg(*std::move(context));
      }
    }
    if (!view->camera.has_value()) continue;
    // A detection without depth readings in its box stays, only without a position.
    absl::StatusOr<Localization> where = Localize(d.box, *view->camera, config.localization);
    if (!where.ok()) continue;
    out->set_has_position(true);
    geometry::PointToV1(where->camera, out->mutable_position_camera());
    if (where->map.has_value()) geometry::PointToV1(*where->map, out->mutable_position_map());
  }
  response->set_detector(detector.name());
  response->set_inference_seconds(absl::ToDoubleSeconds(absl::Now() - start));
  return absl::OkStatus();
}

absl::Status HandleSegmentAndGrasp(const PerceptionConfig& config,
                                   const v1::SegmentAndGraspRequest& request,
                                   v1::SegmentAndGraspResponse* response) {
  if (!request.has_depth() || request.depth().data().empty()) {
    return absl::InvalidArgumentError("SegmentAndGrasp needs the aligned depth image");
  }
  if (!request.has_intrinsics())
    return absl::InvalidArgumentError("SegmentAndGrasp needs the intrinsics");
  if (!request.has_box())
    return absl::InvalidArgumentError("SegmentAndGrasp needs the object's box");
  absl::StatusOr<DecodedView> view = DecodeView(
      request.image(), &request.depth(), &request.intrinsics(),
      request.has_camera_pose() ? &request.camera_pose() : nullptr, config.max_image_pixels);
  if (!view.ok()) return view.status();
  const Box box = BoxFromProto(request.box());
  if (absl::Status s = box.ValidateIn(view->rgb.cols, view->rgb.rows); !s.ok()) return s;
  const CameraView& camera = *view->camera;
  absl::StatusOr<Segmentation> segmentation = Segment(view->rgb, box, camera, config.segmentation);
  if (!segmentation.ok()) {
    if (segmentation.status().code() != absl::StatusCode::kNotFound) return segmentation.status();
    response->set_grasp_found(false);
    response->set_rejection_reason(std::string(segmentation.status().message()));
    return absl::OkStatus();
  }
  response->set_mask_png(EncodePng(segmentation->mask));
  response->set_point_count(static_cast<int>(segmentation->points_camera.size()));
  geometry::PointToV1(segmentation->centroid_camera, response->mutable_centroid_camera());
  // Gravity in the camera frame: from the pose when known, else the camera held level (y down).
  geometry::Vec3 up = {0, -1, 0};
  if (camera.map_T_camera.has_value()) {
    geometry::PointToV1(camera.map_T_camera->Apply(segmentation->centroid_camera),
                        response->mutable_centroid_map());
    const geometry::Se3 camera_R_map = {{0, 0, 0}, camera.map_T_camera->Inverse().q};
    up = camera_R_map.Apply({0, 0, 1});
  }
  const GraspResult grasp =
      ProposeGrasp(segmentation->points_camera, up, segmentation->centroid_camera, config.gripper);
  response->set_grasp_found(grasp.found);
  if (!grasp.found) {
    response->set_rejection_reason(grasp.rejection_reason);
    return absl::OkStatus();
  }
  v1::Grasp* out = response->mutable_grasp();
  const geometry::Se3 camera_T_grasp = GraspPose(grasp);
  geometry::PoseToV1(camera_T_grasp, "camera", out->mutable_pose_camera());
  if (camera.map_T_camera.has_value()) {
    geometry::PoseToV1(*camera.map_T_camera * camera_T_grasp, "map", out->mutable_pose_map());
  }
  out->set_width(grasp.best.width);
  out->set_quality(grasp.best.quality);
  out->set_approach(grasp.best.approach);
  const cv::Point2d pixel = GraspPixel(grasp.centre, camera.intrinsics, segmentation->mask);
  out->set_pixel_x(pixel.x);
  out->set_pixel_y(pixel.y);
  return absl::OkStatus();
}

}  // namespace losae::perception
