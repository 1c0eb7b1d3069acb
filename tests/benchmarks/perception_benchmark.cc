// Perception benchmark (tools/bench.sh perception): aruco detection on a 640×480 rendered scene on
// one core, yolo on the fixture at 640×640, localisation and SegmentAndGrasp latency; first, the
// localisation error on 200 rendered views at 1–3 m against the renderer's exact geometry.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "benchmark/benchmark.h"
#include "common/geometry/pose_v1.h"
#include "opencv2/core/utility.hpp"
#include "services/perception/core/aruco_detector.h"
#include "services/perception/core/image_io.h"
#include "services/perception/core/localization.h"
#include "services/perception/core/yolo_detector.h"
#include "services/perception/service/perception_service.h"
#include "services/perception/testing/rendered_scene.h"

namespace losae::perception {
namespace {

namespace pt = testing;

const LabelMap kLabels = {{3, "hammer"}, {7, "bucket"}, {11, "drill"}};

// Three tools on the ground, 1.5–3 m from the camera, with realistic depth noise and holes.
const pt::Scene& FarmScene() {
  static const pt::Scene* scene = [] {
    auto* s = new pt::Scene(pt::RenderScene({{"hammer", {0, 0, 0}, 0.15, 3},
                                             {"bucket", {-0.8, 0.5, 0}, 0.15, 7},
                                             {"drill", {0.6, -0.4, 0}, 0.15, 11}},
                                            pt::CameraFacing({0, 0, 0}, 0.15, 2.0, 0.3, 0.9)));
    pt::CorruptDepth(&s->view.depth_mm, 0.05, 0.002, 0.002, 1);
    return s;
  }();
  return *scene;
}

double Distance(const geometry::Vec3& a, const geometry::Vec3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

void ReportLocalisationError() {
  auto detector = *ArucoDetector::Create({{5, "bucket"}}, {});
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> range(1.0, 3.0), azimuth(0, 2 * M_PI), height(0.5, 1.1);
  std::vector<double> errors, centre_errors;
  int views = 0, found = 0;
  for (int i = 0; i < 200; ++i) {
    const sim::Point3d base = {2.0, 1.0, i % 4 == 0 ? 0.8 : 0.0};
    pt::Scene scene = pt::RenderScene(
        {{"bucket", base, 0.15, 5}},
        pt::CameraFacing(base, 0.15, range(rng), azimuth(rng), height(rng) + base.z));
    pt::CorruptDepth(&scene.view.depth_mm, 0.05, 0.002, 0.002, static_cast<uint64_t>(i));
    ++views;
    absl::StatusOr<std::vector<Detection>> detections = detector->Detect(scene.view.rgb, 0.8);
    if (!detections.ok() || detections->empty()) continue;
    ++found;
    const Detection& d = detections->front();
    absl::StatusOr<Localization> where = Localize(d.box, scene.Camera(), {});
    if (!where.ok() || !where->map.has_value()) continue;
    errors.push_back(Distance(*where->map, scene.Truth(0, &d.box).surface_map));
    centre_errors.push_back(Distance(*where->map, {base.x, base.y, base.z + 0.075}));
  }
  std::sort(errors.begin(), errors.end());
  std::sort(centre_errors.begin(), centre_errors.end());
  auto at = [](const std::vector<double>& v, double q) {
    return v.empty() ? NAN : v[static_cast<size_t>(q * (v.size() - 1))];
  };
  std::printf(
      "localisation, %d views at 1-3 m, 5%% depth holes, sigma 2 mm + 0.2%%: detected %d, located "
      "%zu\n",
      views, found, errors.size());
  std::printf(
      "  error to the visible surface under the box: median %.1f mm, p90 %.1f mm, max %.1f mm "
      "(target median < 30 mm)\n",
      at(errors, 0.5) * 1000, at(errors, 0.9) * 1000, at(errors, 1.0) * 1000);
  std::printf(
      "  distance to the 15 cm box's centre (for reference, a surface point is up to 75 mm off "
      "it): median %.1f mm\n",
      at(centre_errors, 0.5) * 1000);
}

void BM_ArucoDetect640x480OneCore(benchmark::State& state) {
  cv::setNumThreads(1);
  auto detector = *ArucoDetector::Create(kLabels, {});
  const cv::Mat& rgb = FarmScene().view.rgb;
  size_t detections = 0;
  for (auto _ : state) {
    absl::StatusOr<std::vector<Detection>> found = detector->Detect(rgb, 0.8);
    detections = found->size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["detections"] = static_cast<double>(detections);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  cv::setNumThreads(-1);
}
BENCHMARK(BM_ArucoDetect640x480OneCore)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_YoloFixture640x640(benchmark::State& state) {
  YoloConfig config;
  config.model_path = LOSAE_SOURCE_DIR "/tests/perception/testdata/yolo_fixture.onnx";
  config.class_names_path = LOSAE_SOURCE_DIR "/tests/perception/testdata/yolo_fixture.names";
  auto detector = *YoloDetector::Create(config);
  const cv::Mat rgb(640, 640, CV_8UC3, cv::Scalar(90, 120, 60));
  for (auto _ : state) benchmark::DoNotOptimize(detector->Detect(rgb, 0.8));
}
BENCHMARK(BM_YoloFixture640x640)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Localize(benchmark::State& state) {
  auto detector = *ArucoDetector::Create(kLabels, {});
  const pt::Scene& scene = FarmScene();
  const std::vector<Detection> detections = *detector->Detect(scene.view.rgb, 0.8);
  const CameraView view = scene.Camera();
  for (auto _ : state) {
    for (const Detection& d : detections) benchmark::DoNotOptimize(Localize(d.box, view, {}));
  }
  state.counters["objects"] = static_cast<double>(detections.size());
}
BENCHMARK(BM_Localize)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The whole RPC body: PNG decode, depth, segmentation, grasp, mask PNG encode.
void BM_SegmentAndGrasp640x480(benchmark::State& state) {
  const pt::Scene& scene = FarmScene();
  auto detector = *ArucoDetector::Create(kLabels, {});
  const std::vector<Detection> detections = *detector->Detect(scene.view.rgb, 0.8);
  v1::SegmentAndGraspRequest request;
  request.mutable_image()->set_format(v1::IMAGE_FORMAT_PNG);
  request.mutable_image()->set_data(EncodePng(scene.view.rgb));
  request.mutable_depth()->set_data(EncodeDepth(scene.view.depth_mm));
  request.mutable_depth()->set_rows(480);
  request.mutable_depth()->set_cols(640);
  request.mutable_intrinsics()->set_fx(scene.camera.fx);
  request.mutable_intrinsics()->set_fy(scene.camera.fy);
  request.mutable_intrinsics()->set_cx(scene.camera.cx);
  request.mutable_intrinsics()->set_cy(scene.camera.cy);
  geometry::PoseToV1(pt::ToSe3(scene.pose), "map", request.mutable_camera_pose());
  const Box& box = detections.front().box;
  request.mutable_box()->set_x_min(box.x_min);
  request.mutable_box()->set_y_min(box.y_min);
  request.mutable_box()->set_x_max(box.x_max);
  request.mutable_box()->set_y_max(box.y_max);
  const PerceptionServiceImpl service(*ArucoDetector::Create(kLabels, {}), {});
  bool grasped = false;
  for (auto _ : state) {
    v1::SegmentAndGraspResponse response;
    absl::Status status = service.DoSegmentAndGrasp(request, &response);
    grasped = status.ok() && response.grasp_found();
  }
  state.counters["grasp_found"] = grasped ? 1 : 0;
}
BENCHMARK(BM_SegmentAndGrasp640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace losae::perception

int main(int argc, char** argv) {
  losae::perception::ReportLocalisationError();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
