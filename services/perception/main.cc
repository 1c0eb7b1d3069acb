// losae-perception: detection, 3-D localisation, segmentation and grasp proposal (port 50052,
// metrics 9102).
#include "common/config/flags.h"
#include "common/runtime/access_gate.h"
#include "common/logging/log.h"
#include "common/runtime/server.h"
#include "services/perception/core/detector_factory.h"
#include "services/perception/service/perception_service.h"

int main(int argc, char** argv) {
  losae::runtime::BlockShutdownSignals();
  losae::runtime::ServerOptions options =
      losae::runtime::DefaultServerOptions("perception", 50052, 9102);
  losae::perception::DetectorConfig detector_config;
  losae::perception::PerceptionConfig config;
  double min_confidence = 0.8;
  losae::config::FlagSet flags(
      "losae-perception",
      "Finds objects in camera images, locates them in 3-D and proposes grasps.");
  losae::runtime::AddServerFlags(flags, &options);
  // Called by the orchestrator (and ops tools): per-client rate limits only if asked for.
  losae::runtime::AccessConfig access;
  access.rate_limit = false;
  losae::runtime::AddAccessFlags(flags, &access);
  flags.AddString("detector", &detector_config.detector, "aruco | yolo");
  flags.AddString("label_map", &detector_config.label_map_path,
                  "aruco: marker id → label, as {\"0\": \"hammer\"} or a world file");
  flags.AddString("model", &detector_config.yolo.model_path, "yolo: YOLOv8 ONNX model");
  flags.AddString("class_names", &detector_config.yolo.class_names_path,
                  "yolo: class names, one per line in the model's order");
  flags.AddInt("input_size", &detector_config.yolo.input_size,
               "yolo: the model's square input side");
  flags.AddDouble("min_confidence", &min_confidence,
                  "default detection threshold (the paper's 0.8)");
  flags.AddDouble("gripper_max_opening", &config.gripper.max_opening_m, "metres the gripper opens");
  flags.AddInt("max_image_pixels", &config.max_image_pixels,
               "images of more pixels are refused before decoding (default 4096 × 4096)");
  flags.AddInt("max_concurrent_requests", &config.max_concurrent_requests,
               "requests decoding or detecting at once; more wait, then RESOURCE_EXHAUSTED");
  flags.AddDuration("overload_wait", &config.overload_wait,
                    "how long a request waits for a free slot before RESOURCE_EXHAUSTED");
  flags.AddDouble("depth_tolerance", &config.localization.depth_tolerance_m,
                  "metres around the object's depth that still belong to it");
  losae::config::ParseOrExit(flags, argc, argv);
  losae::log::SetServiceName("perception");
  detector_config.aruco.min_confidence = min_confidence;
  detector_config.yolo.min_confidence = min_confidence;
  config.segmentation.depth.depth_tolerance_m = config.localization.depth_tolerance_m;
  if (absl::Status status = config.Validate(); !status.ok()) {
    losae::log::Error("invalid configuration", {{"error", status}});
    return 2;
  }
  absl::StatusOr<std::unique_ptr<losae::perception::Detector>> detector =
      losae::perception::CreateDetector(detector_config);
  if (!detector.ok()) {
    losae::log::Error("cannot create the detector", {{"error", detector.status()}});
    return 2;
  }
  losae::log::Info("detector ready", {{"detector", (*detector)->name()},
                                      {"labels", static_cast<int>((*detector)->Labels().size())}});
  losae::perception::PerceptionServiceImpl service(*std::move(detector), config);
  auto gate = losae::runtime::MakeAccessGate(access, "losae.v1.PerceptionService", &options.reflection);
  if (!gate.ok()) return 2;
  service.set_gate(gate->get());
  return losae::runtime::RunServer(
      options, {losae::runtime::ServiceOf<losae::v1::PerceptionService>(&service)});
}
