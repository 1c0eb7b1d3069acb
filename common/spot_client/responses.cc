#include "common/spot_client/responses.h"

#include <cmath>
#include <cstring>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/spot_client/pose_proto.h"
#include "common/spot_client/robot_error.h"
#include "google/protobuf/util/time_util.h"

namespace losae::spot {

namespace api = bosdyn::api;
using geometry::Se3;
using google::protobuf::util::TimeUtil;

namespace {

// Rows × cols of an image header, when both are within 1..kMaxImageSide.
absl::StatusOr<size_t> PixelCount(const api::Image& image, absl::string_view what) {
  if (image.cols() < 1 || image.rows() < 1 || image.cols() > kMaxImageSide ||
      image.rows() > kMaxImageSide) {
    return absl::DataLossError(absl::StrCat(what, " image is ", image.cols(), "×", image.rows(),
                                            " (each side must be within 1..", kMaxImageSide, ")"));
  }
  return static_cast<size_t>(image.cols()) * static_cast<size_t>(image.rows());
}

}  // namespace

absl::StatusOr<HandCapture> HandCaptureFromResponse(const api::GetImageResponse& response) {
  const api::ImageResponse* color = nullptr;
  const api::ImageResponse* depth = nullptr;
  for (const api::ImageResponse& r : response.image_responses()) {
    if (r.status() != api::ImageResponse::STATUS_OK) {
      return MakeRobotError(RobotError::kUnavailable,
                            absl::StrCat("image ", r.source().name(), ": ",
                                         api::ImageResponse::Status_Name(r.status())));
    }
    const api::ImageResponse** slot = r.source().name() == kHandDepthSource   ? &depth
                                      : r.source().name() == kHandColorSource ? &color
                                                                              : nullptr;
    if (slot == nullptr || *slot != nullptr) {
      return absl::DataLossError(
          absl::StrCat("expected one ", kHandColorSource, " and one ", kHandDepthSource,
                       " image, got \"", r.source().name(), "\""));
    }
    *slot = &r;
  }
  if (color == nullptr || depth == nullptr) {
    return absl::DataLossError(absl::StrCat("expected one ", kHandColorSource, " and one ",
                                            kHandDepthSource, " image, got ",
                                            response.image_responses_size(), " images"));
  }
  HandCapture capture;
  CameraImage& image = capture.image;

  const api::Image& rgb = color->shot().image();
  absl::StatusOr<size_t> pixels = PixelCount(rgb, "colour");
  if (!pixels.ok()) return pixels.status();
  if (rgb.format() != api::Image::FORMAT_RAW || rgb.data().size() != *pixels * 3) {
    return absl::DataLossError(absl::StrCat("colour image: ", rgb.data().size(), " bytes for ",
                                            rgb.cols(), "×", rgb.rows(), " RGB (RAW expected)"));
  }
  image.width = rgb.cols();
  image.height = rgb.rows();
  image.rgb.assign(rgb.data().begin(), rgb.data().end());
  const auto& intrinsics = color->source().pinhole().intrinsics();
  image.fx = intrinsics.focal_length().x();
  image.fy = intrinsics.focal_length().y();
  image.cx = intrinsics.principal_point().x();
  image.cy = intrinsics.principal_point().y();
  for (double v : {image.fx, image.fy, image.cx, image.cy}) {
    if (!std::isfinite(v)) return absl::DataLossError("colour camera: intrinsics not finite");
  }
  absl::StatusOr<Se3> odom_T_camera = FrameTreeTransform(
      color->shot().transforms_snapshot(), "odom", color->shot().frame_name_image_sensor());
  if (!odom_T_camera.ok()) return odom_T_camera.status();
  image.odom_T_camera = *odom_T_camera;
  // In nanoseconds it must fit 64 bits (until the year 2262).
  const google::protobuf::Timestamp& taken = color->shot().acquisition_time();
  if (!(taken.seconds() > -9'000'000'000 && taken.seconds() < 9'000'000'000 &&
        taken.nanos() >= 0 && taken.nanos() < 1'000'000'000)) {
    return absl::DataLossError(absl::StrCat("colour image: acquisition_time ", taken.seconds(),
                                            " s ", taken.nanos(), " ns is out of range"));
  }
  image.time = absl::FromUnixNanos(TimeUtil::TimestampToNanoseconds(taken));
  capture.color = *color;

  const api::Image& d = depth->shot().image();
  if (d.cols() != rgb.cols() || d.rows() != rgb.rows()) {
    return absl::DataLossError(absl::StrCat("depth image is ", d.cols(), "×", d.rows(),
                                            ", colour ", rgb.cols(), "×", rgb.rows(),
                                            ": they must be aligned"));
  }
  if (d.format() != api::Image::FORMAT_RAW || d.data().size() != *pixels * 2) {
    return absl::DataLossError(absl::StrCat("depth image: ", d.data().size(), " bytes for ",
                                            d.cols(), "×", d.rows(), " DEPTH_U16 (RAW expected)"));
  }
  image.depth_mm.resize(*pixels);
  std::memcpy(image.depth_mm.data(), d.data().data(), *pixels * 2);
  if (std::isfinite(depth->source().depth_scale()) && depth->source().depth_scale() > 0)
    image.depth_scale = depth->source().depth_scale();
  return capture;
}

RobotMap MapFromGraph(const api::graph_nav::Graph& graph) {
  RobotMap map;
  for (const api::graph_nav::Waypoint& w : graph.waypoints()) {
    const Se3 ko_T_waypoint = PoseFromProto(w.waypoint_tform_ko()).Inverse();
    map.waypoints.push_back({w.id(), w.annotations().name(), ko_T_waypoint.t.x, ko_T_waypoint.t.y});
  }
  for (const api::graph_nav::Edge& e : graph.edges()) {
    const auto& offset = e.from_tform_to().position();
    const double length = e.annotations().has_cost()
                              ? e.annotations().cost().value()
                              : std::sqrt(offset.x() * offset.x() + offset.y() * offset.y() +
                                          offset.z() * offset.z());
    map.edges.push_back({e.id().from_waypoint(), e.id().to_waypoint(), length});
  }
  return map;
}

}  // namespace losae::spot
