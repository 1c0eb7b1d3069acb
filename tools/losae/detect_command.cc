// losae detect IMAGE [--depth D.png] [--intrinsics fx,fy,cx,cy | --camera camera.json] [--out F]
// Detections in an image (a file, or what `losae robot capture` wrote), in-process with the same
// detector flags as losae-perception, or through a running service with --addr.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/config/flags.h"
#include "common/runtime/channel.h"
#include "common/runtime/grpc_status.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "losae/v1/perception.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "services/perception/core/detector_factory.h"
#include "services/perception/core/image_io.h"
#include "services/perception/service/perception_service.h"
#include "tools/losae/command.h"

namespace losae::cli {
namespace {

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "losae detect: %s\n", std::string(status.message()).c_str());
  return 1;
}

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open ", path));
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// The image as the service takes it: PNG and JPEG files as they are, anything else OpenCV reads
// as raw RGB.
absl::Status FillImage(const std::string& path, v1::Image* image) {
  const std::string lower = absl::AsciiStrToLower(path);
  if (absl::EndsWith(lower, ".png") || absl::EndsWith(lower, ".jpg") ||
      absl::EndsWith(lower, ".jpeg")) {
    absl::StatusOr<std::string> bytes = ReadFile(path);
    if (!bytes.ok()) return bytes.status();
    image->set_data(*std::move(bytes));
    image->set_format(absl::EndsWith(lower, ".png") ? v1::IMAGE_FORMAT_PNG : v1::IMAGE_FORMAT_JPEG);
    return absl::OkStatus();
  }
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty())
    return absl::InvalidArgumentError(absl::StrCat("cannot read ", path, " as an image"));
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  image->set_data(std::string(reinterpret_cast<const char*>(rgb.data), rgb.total() * 3));
  image->set_format(v1::IMAGE_FORMAT_RAW_RGB_U8);
  image->set_rows(rgb.rows);
  image->set_cols(rgb.cols);
  return absl::OkStatus();
}

absl::Status FillDepth(const std::string& path, double scale, v1::DepthImage* depth) {
  cv::Mat values = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (values.empty() || values.type() != CV_16UC1) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": expected a 16-bit single-channel depth PNG"));
  }
  depth->set_data(perception::EncodeDepth(values));
  depth->set_rows(values.rows);
  depth->set_cols(values.cols);
  depth->set_depth_scale(scale);
  return absl::OkStatus();
}

absl::Status ParseIntrinsics(const std::string& text, v1::CameraIntrinsics* out) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  double v[4];
  if (parts.size() != 4) return absl::InvalidArgumentError("--intrinsics wants fx,fy,cx,cy");
  for (int i = 0; i < 4; ++i) {
    if (!absl::SimpleAtod(parts[static_cast<size_t>(i)], &v[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("--intrinsics: \"", parts[static_cast<size_t>(i)], "\" is not a number"));
    }
  }
  out->set_fx(v[0]);
  out->set_fy(v[1]);
  out->set_cx(v[2]);
  out->set_cy(v[3]);
  return absl::OkStatus();
}

// camera.json as `losae robot capture` writes it: intrinsics, depth scale, and the camera pose in
// the map (map_T_camera, when the robot was localized) or else in odometry (odom_T_camera).
absl::Status ReadCameraFile(const std::string& path, v1::DetectRequest* request) {
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  const nlohmann::json camera = nlohmann::json::parse(*text, nullptr, false);
  try {
    v1::CameraIntrinsics* k = request->mutable_intrinsics();
    k->set_fx(camera.at("fx").get<double>());
    k->set_fy(camera.at("fy").get<double>());
    k->set_cx(camera.at("cx").get<double>());
    k->set_cy(camera.at("cy").get<double>());
    k->set_width(camera.value("width", 0));
    k->set_height(camera.value("height", 0));
    if (request->has_depth())
      request->mutable_depth()->set_depth_scale(camera.value("depth_scale", 1000.0));
    const char* frame = camera.contains("map_T_camera") ? "map" : "odom";
    if (camera.contains(absl::StrCat(frame, "_T_camera"))) {
      const auto& pose = camera.at(absl::StrCat(frame, "_T_camera"));
      const auto& t = pose.at("position");
      const auto& q = pose.at("rotation_wxyz");
      v1::Pose* p = request->mutable_camera_pose();
      p->mutable_position()->set_x(t.at(0).get<double>());
      p->mutable_position()->set_y(t.at(1).get<double>());
      p->mutable_position()->set_z(t.at(2).get<double>());
      p->mutable_rotation()->set_w(q.at(0).get<double>());
      p->mutable_rotation()->set_x(q.at(1).get<double>());
      p->mutable_rotation()->set_y(q.at(2).get<double>());
      p->mutable_rotation()->set_z(q.at(3).get<double>());
      p->set_frame(frame);
    }
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a camera file (", e.what(), ")"));
  }
  return absl::OkStatus();
}

absl::Status Annotate(const std::string& image_path, const v1::DetectResponse& response,
                      const std::string& out_path) {
  cv::Mat image = cv::imread(image_path, cv::IMREAD_COLOR);
  if (image.empty()) return absl::InvalidArgumentError(absl::StrCat("cannot read ", image_path));
  for (const v1::Detection& d : response.detections()) {
    const cv::Point top_left(static_cast<int>(d.box().x_min()), static_cast<int>(d.box().y_min()));
    const cv::Point bottom_right(static_cast<int>(d.box().x_max()),
                                 static_cast<int>(d.box().y_max()));
    cv::rectangle(image, top_left, bottom_right, cv::Scalar(0, 220, 0), 2);
    const std::string text = absl::StrFormat("%s %.2f", d.label(), d.confidence());
    cv::putText(image, text, top_left + cv::Point(0, -4), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 3);
    cv::putText(image, text, top_left + cv::Point(0, -4), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 255, 0), 1);
  }
  if (!cv::imwrite(out_path, image))
    return absl::UnavailableError(absl::StrCat("cannot write ", out_path));
  return absl::OkStatus();
}

}  // namespace

int RunDetectCommand(const CommandArgs& args) {
  perception::DetectorConfig detector_config;
  std::string depth_path, intrinsics, camera_path, out_path, labels;
  runtime::ChannelOptions server;
  std::string& addr = server.address;
  double depth_scale = 1000, min_confidence = -1;
  bool json = false;
  config::FlagSet flags("losae detect IMAGE",
                        "Detect (and with depth, locate) objects in an image.");
  flags.AddString("depth", &depth_path, "aligned 16-bit depth PNG");
  flags.AddDouble("depth_scale", &depth_scale, "depth values per metre");
  flags.AddString("intrinsics", &intrinsics, "fx,fy,cx,cy of the camera");
  flags.AddString("camera", &camera_path,
                  "camera.json from `losae robot capture` (intrinsics and pose)");
  flags.AddString("out", &out_path, "write the image with boxes and labels here");
  flags.AddString("labels", &labels, "only these labels, comma-separated");
  flags.AddDouble("min_confidence", &min_confidence, "threshold (default: the detector's, 0.8)");
  flags.AddString("addr", &addr, "a running losae-perception (default: detect in-process)");
  runtime::AddChannelFlags(flags, "", &server, /*with_token=*/true);
  flags.AddString("detector", &detector_config.detector, "in-process: aruco | yolo");
  flags.AddString("label_map", &detector_config.label_map_path,
                  "in-process aruco: label map or world file");
  flags.AddString("model", &detector_config.yolo.model_path, "in-process yolo: ONNX model");
  flags.AddString("class_names", &detector_config.yolo.class_names_path,
                  "in-process yolo: class names");
  flags.AddBool("json", &json, "print the response as JSON");
  bool help = false;
  absl::StatusOr<std::vector<std::string>> positional =
      ParseCommandFlags(flags, args, CommandEnvPrefix("detect"), &help);
  if (help) return 0;
  if (!positional.ok() || positional->size() != 1) {
    std::fprintf(stderr,
                 "%susage: losae detect IMAGE [--depth D.png --intrinsics fx,fy,cx,cy | --camera "
                 "F] [--out F]\n",
                 positional.ok() ? "" : absl::StrCat(positional.status().message(), "\n").c_str());
    return 2;
  }
  const std::string image_path = positional->front();
  v1::DetectRequest request;
  if (absl::Status s = FillImage(image_path, request.mutable_image()); !s.ok()) return Fail(s);
  if (!depth_path.empty()) {
    if (absl::Status s = FillDepth(depth_path, depth_scale, request.mutable_depth()); !s.ok())
      return Fail(s);
  }
  if (!camera_path.empty()) {
    if (absl::Status s = ReadCameraFile(camera_path, &request); !s.ok()) return Fail(s);
  } else if (!intrinsics.empty()) {
    if (absl::Status s = ParseIntrinsics(intrinsics, request.mutable_intrinsics()); !s.ok())
      return Fail(s);
  }
  if (min_confidence >= 0) request.set_min_confidence(min_confidence);
  for (absl::string_view label : absl::StrSplit(labels, ',', absl::SkipEmpty())) {
    request.add_labels(std::string(label));
  }

  v1::DetectResponse response;
  if (!addr.empty()) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = runtime::MakeChannel(server);
    if (!channel.ok()) return Fail(channel.status());
    auto stub = v1::PerceptionService::NewStub(*channel);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    const grpc::Status status = stub->Detect(&context, request, &response);
    if (!status.ok())
      return Fail(runtime::FromGrpcStatus(status, absl::StrCat("Detect at ", addr)));
  } else {
    absl::StatusOr<std::unique_ptr<perception::Detector>> detector =
        perception::CreateDetector(detector_config);
    if (!detector.ok()) return Fail(detector.status());
    const perception::PerceptionServiceImpl service(*std::move(detector), {});
    if (absl::Status s = service.DoDetect(request, &response); !s.ok()) return Fail(s);
  }

  if (json) {
    std::string text;
    google::protobuf::util::JsonPrintOptions options;
    options.add_whitespace = true;
    options.preserve_proto_field_names = true;
    (void)google::protobuf::util::MessageToJsonString(response, &text, options);
    std::fputs(text.c_str(), stdout);
  } else {
    std::printf("%-22s %6s  %-27s %s\n", "label", "conf", "box (x0 y0 x1 y1)",
                "position (map, else camera)");
    for (const v1::Detection& d : response.detections()) {
      std::string where = "-";
      if (d.has_position()) {
        const v1::Point3& p = request.has_camera_pose() ? d.position_map() : d.position_camera();
        where = absl::StrFormat("%.2f %.2f %.2f m", p.x(), p.y(), p.z());
      }
      std::printf("%-22s %6.3f  %5.0f %5.0f %5.0f %5.0f    %s\n", d.label().c_str(), d.confidence(),
                  d.box().x_min(), d.box().y_min(), d.box().x_max(), d.box().y_max(),
                  where.c_str());
    }
    std::printf("%d detection(s) by %s in %.1f ms\n", response.detections_size(),
                response.detector().c_str(), response.inference_seconds() * 1000);
  }
  if (!out_path.empty()) {
    if (absl::Status s = Annotate(image_path, response, out_path); !s.ok()) return Fail(s);
    std::fprintf(stderr, "wrote %s\n", out_path.c_str());
  }
  return 0;
}

}  // namespace losae::cli
