// The real losae-perception over gRPC: rendered scenes through Detect and SegmentAndGrasp, every
// bad input of the API, random and truncated bytes, and the yolo backend on its fixture.
#include <cmath>
#include <fstream>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/geometry/pose_v1.h"
#include "gmock/gmock.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "losae/v1/perception.grpc.pb.h"
#include "opencv2/imgcodecs.hpp"
#include "services/perception/core/image_io.h"
#include "services/perception/testing/rendered_scene.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/timing.h"

namespace losae {
namespace {

using ::testing::HasSubstr;
namespace pt = perception::testing;

constexpr char kLabelMap[] = R"({"3": "hammer", "7": "bucket", "11": "drill"})";

class PerceptionServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string path = ::testing::TempDir() + "/perception_labels.json";
    std::ofstream(path) << kLabelMap;
    absl::StatusOr<testing::RunningService> started =
        testing::StartService(LOSAE_PERCEPTION, {"--label_map=" + path});
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = new testing::RunningService(*std::move(started));
    stub_ = v1::PerceptionService::NewStub(
                grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()))
                .release();
  }
  static void TearDownTestSuite() {
    delete stub_;
    delete server_;
  }

  static grpc::Status Detect(const v1::DetectRequest& request, v1::DetectResponse* response) {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(20)));
    return stub_->Detect(&context, request, response);
  }
  static grpc::Status SegmentAndGrasp(const v1::SegmentAndGraspRequest& request,
                                      v1::SegmentAndGraspResponse* response) {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(20)));
    return stub_->SegmentAndGrasp(&context, request, response);
  }

  // A hammer on the ground 1.8 m in front of the hand camera, a bucket behind it and to the side.
  static pt::Scene HammerScene() {
    return pt::RenderScene({{"hammer", {0, 0, 0}, 0.15, 3}, {"bucket", {-0.9, -0.2, 0}, 0.15, 7}},
                           pt::CameraFacing({0, 0, 0}, 0.15, 1.8, 0.5, 0.9));
  }

  static void FillImage(const pt::Scene& scene, v1::ImageFormat format, v1::Image* image) {
    image->set_format(format);
    image->set_rows(scene.view.rgb.rows);
    image->set_cols(scene.view.rgb.cols);
    if (format == v1::IMAGE_FORMAT_PNG) image->set_data(perception::EncodePng(scene.view.rgb));
    if (format == v1::IMAGE_FORMAT_JPEG)
      image->set_data(perception::EncodeJpeg(scene.view.rgb, 95));
    if (format == v1::IMAGE_FORMAT_RAW_RGB_U8) {
      image->set_data(std::string(reinterpret_cast<const char*>(scene.view.rgb.data),
                                  scene.view.rgb.total() * 3));
    }
  }

  template <typename Request>
  static void FillCamera(const pt::Scene& scene, Request* request) {
    request->mutable_depth()->set_data(perception::EncodeDepth(scene.view.depth_mm));
    request->mutable_depth()->set_rows(scene.view.depth_mm.rows);
    request->mutable_depth()->set_cols(scene.view.depth_mm.cols);
    request->mutable_depth()->set_depth_scale(1000);
    v1::CameraIntrinsics* k = request->mutable_intrinsics();
    k->set_fx(scene.camera.fx);
    k->set_fy(scene.camera.fy);
    k->set_cx(scene.camera.cx);
    k->set_cy(scene.camera.cy);
    k->set_width(scene.camera.width);
    k->set_height(scene.camera.height);
    geometry::PoseToV1(pt::ToSe3(scene.pose), "map", request->mutable_camera_pose());
  }

  static v1::DetectRequest HammerRequest(v1::ImageFormat format = v1::IMAGE_FORMAT_PNG) {
    v1::DetectRequest request;
    const pt::Scene scene = HammerScene();
    FillImage(scene, format, request.mutable_image());
    FillCamera(scene, &request);
    return request;
  }

  static void ExpectInvalid(const v1::DetectRequest& request, const std::string& why) {
    v1::DetectResponse response;
    const grpc::Status status = Detect(request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << why << ": " << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr(why));
  }

  static testing::RunningService* server_;
  static v1::PerceptionService::Stub* stub_;
};

testing::RunningService* PerceptionServiceTest::server_ = nullptr;
v1::PerceptionService::Stub* PerceptionServiceTest::stub_ = nullptr;

TEST_F(PerceptionServiceTest, ListLabels) {
  grpc::ClientContext context;
  v1::ListLabelsResponse response;
  ASSERT_TRUE(stub_->ListLabels(&context, {}, &response).ok());
  EXPECT_EQ(response.detector(), "aruco");
  EXPECT_THAT(response.labels(), ::testing::ElementsAre("bucket", "drill", "hammer"));
}

TEST_F(PerceptionServiceTest, DetectsAndLocatesInEveryImageFormat) {
  const pt::Scene scene = HammerScene();
  for (v1::ImageFormat format :
       {v1::IMAGE_FORMAT_PNG, v1::IMAGE_FORMAT_JPEG, v1::IMAGE_FORMAT_RAW_RGB_U8}) {
    v1::DetectResponse response;
    const grpc::Status status = Detect(HammerRequest(format), &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_EQ(response.detector(), "aruco");
    ASSERT_EQ(response.detections_size(), 2) << v1::ImageFormat_Name(format);
    for (const v1::Detection& d : response.detections()) {
      const int index = d.label() == "hammer" ? 0 : 1;
      EXPECT_EQ(d.marker_id(), index == 0 ? 3 : 7);
      EXPECT_GE(d.confidence(), 0.8);
      ASSERT_TRUE(d.has_position());
      const perception::Box box{d.box().x_min(), d.box().y_min(), d.box().x_max(), d.box().y_max()};
      const pt::SceneTruth truth = scene.Truth(index, &box);
      EXPECT_NEAR(d.position_map().x(), truth.surface_map.x, 0.03);
      EXPECT_NEAR(d.position_map().y(), truth.surface_map.y, 0.03);
      EXPECT_NEAR(d.position_map().z(), truth.surface_map.z, 0.03);
      EXPECT_NEAR(d.position_camera().z(), truth.surface_camera.z, 0.03);
    }
  }
}

TEST_F(PerceptionServiceTest, LabelFilterThresholdAndNoDepth) {
  v1::DetectRequest request = HammerRequest();
  request.add_labels("bucket");
  v1::DetectResponse response;
  ASSERT_TRUE(Detect(request, &response).ok());
  ASSERT_EQ(response.detections_size(), 1);
  EXPECT_EQ(response.detections(0).label(), "bucket");

  request = HammerRequest();
  request.set_min_confidence(1.0);
  response.Clear();
  ASSERT_TRUE(Detect(request, &response).ok());
  EXPECT_EQ(response.detections_size(), 0);

  request = HammerRequest();
  request.clear_depth();
  request.clear_intrinsics();
  response.Clear();
  ASSERT_TRUE(Detect(request, &response).ok());
  ASSERT_EQ(response.detections_size(), 2);
  EXPECT_FALSE(response.detections(0).has_position());
}

TEST_F(PerceptionServiceTest, CropsOfTheDetectionsWhenAsked) {
  v1::DetectRequest request = HammerRequest();
  v1::DetectResponse plain;
  ASSERT_TRUE(Detect(request, &plain).ok());
  for (const v1::Detection& d : plain.detections()) EXPECT_TRUE(d.crop_jpeg().empty());
  request.set_crop_jpeg_max_bytes(8 * 1024);
  v1::DetectResponse cropped;
  ASSERT_TRUE(Detect(request, &cropped).ok());
  ASSERT_EQ(cropped.detections_size(), 2);
  for (const v1::Detection& d : cropped.detections()) {
    ASSERT_FALSE(d.crop_jpeg().empty()) << d.label();
    EXPECT_LE(d.crop_jpeg().size(), 8u * 1024);
    EXPECT_EQ(d.crop_jpeg().substr(0, 2), "\xff\xd8");
  }
  request.set_crop_jpeg_max_bytes(-1);
  ExpectInvalid(request, "crop_jpeg_max_bytes must be within 0..1048576, got -1");
}

TEST_F(PerceptionServiceTest, SegmentAndGraspTheHammer) {
  const pt::Scene scene = HammerScene();
  v1::DetectResponse detected;
  ASSERT_TRUE(Detect(HammerRequest(), &detected).ok());
  const v1::Detection* hammer = nullptr;
  for (const v1::Detection& d : detected.detections()) {
    if (d.label() == "hammer") hammer = &d;
  }
  ASSERT_NE(hammer, nullptr);
  v1::SegmentAndGraspRequest request;
  FillImage(scene, v1::IMAGE_FORMAT_PNG, request.mutable_image());
  FillCamera(scene, &request);
  *request.mutable_box() = hammer->box();
  v1::SegmentAndGraspResponse response;
  const grpc::Status status = SegmentAndGrasp(request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_TRUE(response.grasp_found()) << response.rejection_reason();
  EXPECT_GT(response.point_count(), 500);
  const cv::Mat mask = cv::imdecode(cv::Mat(1, static_cast<int>(response.mask_png().size()),
                                            CV_8UC1, const_cast<char*>(response.mask_png().data())),
                                    cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(mask.size(), scene.view.rgb.size());
  const pt::SceneTruth truth = scene.Truth(0);
  EXPECT_GT(cv::countNonZero(mask & truth.mask), 0.9 * cv::countNonZero(mask | truth.mask));
  EXPECT_NEAR(response.centroid_map().x(), truth.surface_map.x, 0.03);
  EXPECT_NEAR(response.centroid_map().y(), truth.surface_map.y, 0.03);
  EXPECT_LE(response.grasp().width(), 0.165);
  EXPECT_GT(response.grasp().quality(), 0);
  EXPECT_THAT(response.grasp().approach(), ::testing::AnyOf("top", "side"));
  EXPECT_EQ(response.grasp().pose_map().frame(), "map");
  const int px = static_cast<int>(response.grasp().pixel_x()),
            py = static_cast<int>(response.grasp().pixel_y());
  EXPECT_NE(truth.mask.at<uint8_t>(py, px), 0) << "the pick pixel is on the hammer";
  // The grasp is on the hammer, in the map frame.
  EXPECT_NEAR(response.grasp().pose_map().position().x(), 0.0, 0.1);
  EXPECT_NEAR(response.grasp().pose_map().position().y(), 0.0, 0.1);

  // A box without a single depth reading: nothing to grasp, said so.
  request.mutable_depth()->set_data(std::string(request.depth().data().size(), '\0'));
  *request.mutable_box() = v1::BoundingBox();
  request.mutable_box()->set_x_min(10);
  request.mutable_box()->set_y_min(5);
  request.mutable_box()->set_x_max(60);
  request.mutable_box()->set_y_max(30);
  response.Clear();
  ASSERT_TRUE(SegmentAndGrasp(request, &response).ok());
  EXPECT_FALSE(response.grasp_found());
  EXPECT_THAT(response.rejection_reason(), HasSubstr("depth"));
}

TEST_F(PerceptionServiceTest, BadInputIsRejectedNamingTheProblem) {
  v1::DetectRequest request = HammerRequest();
  request.mutable_image()->set_data("definitely not a png");
  ExpectInvalid(request, "not PNG data");

  request = HammerRequest(v1::IMAGE_FORMAT_RAW_RGB_U8);
  request.mutable_image()->set_cols(639);
  ExpectInvalid(request, "639×480 needs 920160 bytes, got 921600");

  request = HammerRequest();
  request.mutable_depth()->set_data(request.depth().data().substr(0, 1000));
  ExpectInvalid(request, "depth");

  request = HammerRequest();
  request.mutable_depth()->set_rows(240);
  request.mutable_depth()->set_cols(320);
  request.mutable_depth()->set_data(std::string(240 * 320 * 2, '\1'));
  ExpectInvalid(request, "must be aligned");

  request = HammerRequest();
  request.mutable_image()->set_format(v1::IMAGE_FORMAT_UNSPECIFIED);
  ExpectInvalid(request, "image.format");

  request = HammerRequest();
  request.mutable_intrinsics()->set_fx(0);
  ExpectInvalid(request, "focal lengths must be positive");
  request = HammerRequest();
  request.mutable_intrinsics()->set_cy(std::nan(""));
  ExpectInvalid(request, "non-finite");
  request = HammerRequest();
  request.clear_intrinsics();
  ExpectInvalid(request, "without intrinsics");
  request = HammerRequest();
  request.mutable_camera_pose()->mutable_rotation()->Clear();
  ExpectInvalid(request, "quaternion is zero");
  request = HammerRequest();
  request.set_min_confidence(2);
  ExpectInvalid(request, "min_confidence");

  // A PNG whose header claims 9000 × 10: refused before anything is allocated.
  cv::Mat small(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  std::string png = perception::EncodePng(small);
  png[16] = 0;
  png[17] = 0;
  png[18] = 0x23;
  png[19] = 0x28;  // width 9000
  request = HammerRequest();
  request.clear_depth();
  request.mutable_image()->set_data(png);
  request.mutable_image()->set_rows(0);
  request.mutable_image()->set_cols(0);
  ExpectInvalid(request, "at most 8192 pixels a side");
  request.mutable_image()->set_format(v1::IMAGE_FORMAT_RAW_RGB_U8);
  request.mutable_image()->set_rows(9000);
  request.mutable_image()->set_cols(2);
  ExpectInvalid(request, "at most 8192 pixels a side");

  // SegmentAndGrasp: a box outside the image, or none.
  const pt::Scene scene = HammerScene();
  v1::SegmentAndGraspRequest grasp;
  FillImage(scene, v1::IMAGE_FORMAT_PNG, grasp.mutable_image());
  FillCamera(scene, &grasp);
  grasp.mutable_box()->set_x_min(600);
  grasp.mutable_box()->set_y_min(10);
  grasp.mutable_box()->set_x_max(700);
  grasp.mutable_box()->set_y_max(50);
  v1::SegmentAndGraspResponse response;
  grpc::Status status = SegmentAndGrasp(grasp, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("outside the 640×480 image"));
  grasp.clear_box();
  status = SegmentAndGrasp(grasp, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("box"));
  grasp.clear_depth();
  status = SegmentAndGrasp(grasp, &response);
  EXPECT_THAT(status.error_message(), HasSubstr("depth"));
}

TEST_F(PerceptionServiceTest, RandomAndTruncatedBytesAreInvalidNeverACrash) {
  std::mt19937_64 rng(20261213);
  const v1::DetectRequest valid_png = HammerRequest(v1::IMAGE_FORMAT_PNG);
  const v1::DetectRequest valid_jpeg = HammerRequest(v1::IMAGE_FORMAT_JPEG);
  int invalid = 0, accepted = 0;
  for (int i = 0; i < 300; ++i) {
    v1::DetectRequest request = i % 2 == 0 ? valid_png : valid_jpeg;
    request.clear_depth();
    request.clear_intrinsics();
    std::string data = request.image().data();
    const int kind = i % 3;
    if (kind == 0) {  // random bytes, any length, any format
      data.assign(std::uniform_int_distribution<size_t>(0, 4096)(rng), '\0');
      for (char& c : data) c = static_cast<char>(rng());
      const v1::ImageFormat formats[] = {v1::IMAGE_FORMAT_PNG, v1::IMAGE_FORMAT_JPEG,
                                         v1::IMAGE_FORMAT_RAW_RGB_U8};
      request.mutable_image()->set_format(formats[rng() % 3]);
    } else if (kind == 1) {  // truncated
      data.resize(std::uniform_int_distribution<size_t>(0, data.size() - 1)(rng));
    } else {  // a valid header with bytes flipped in the body: may decode, must not crash
      for (int k = 0; k < 20; ++k) data[64 + rng() % (data.size() - 80)] = static_cast<char>(rng());
    }
    request.mutable_image()->set_data(data);
    v1::DetectResponse response;
    const grpc::Status status = Detect(request, &response);
    if (kind == 2) {
      EXPECT_TRUE(status.ok() || status.error_code() == grpc::StatusCode::INVALID_ARGUMENT)
          << status.error_code() << " " << status.error_message();
      accepted += status.ok();
    } else {
      EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
          << "case " << i << ": " << status.error_message();
      invalid += status.error_code() == grpc::StatusCode::INVALID_ARGUMENT;
    }
  }
  EXPECT_EQ(invalid, 200);
  // Still serving, and still right.
  v1::DetectResponse response;
  ASSERT_TRUE(Detect(HammerRequest(), &response).ok());
  EXPECT_EQ(response.detections_size(), 2);
  EXPECT_FALSE(server_->process.WaitExit(absl::ZeroDuration()).has_value());
}

TEST_F(PerceptionServiceTest, AnImageOfTooManyPixelsIsRefusedBeforeDecoding) {
  // 8192 × 8192 of one colour: a small PNG that would cost seconds and hundreds of MB to decode.
  const cv::Mat flat(8192, 8192, CV_8UC3, cv::Scalar(40, 90, 40));
  v1::DetectRequest request;
  request.mutable_image()->set_format(v1::IMAGE_FORMAT_PNG);
  request.mutable_image()->set_data(perception::EncodePng(flat));
  v1::DetectResponse response;
  const absl::Time start = absl::Now();
  const grpc::Status status = Detect(request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("max_image_pixels"));
  EXPECT_LT(absl::Now() - start, testing::Bound(absl::Seconds(2)));
}

TEST(PerceptionOverloadTest, RequestsBeyondTheConcurrencyBoundAreResourceExhausted) {
  const std::string path = ::testing::TempDir() + "/perception_labels_overload.json";
  std::ofstream(path) << kLabelMap;
  absl::StatusOr<testing::RunningService> server = testing::StartService(
      LOSAE_PERCEPTION,
      {"--label_map=" + path, "--max_concurrent_requests=1", "--overload_wait=0s"});
  ASSERT_TRUE(server.ok()) << server.status();
  auto stub = v1::PerceptionService::NewStub(
      grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials()));
  // Large (but allowed) images keep the one slot busy for a while.
  const cv::Mat busy(4096, 4096, CV_8UC3, cv::Scalar(40, 90, 40));
  v1::DetectRequest request;
  request.mutable_image()->set_format(v1::IMAGE_FORMAT_PNG);
  request.mutable_image()->set_data(perception::EncodePng(busy));
  std::vector<std::thread> callers;
  std::mutex mu;
  std::vector<grpc::StatusCode> codes;
  for (int i = 0; i < 4; ++i) {
    callers.emplace_back([&] {
      grpc::ClientContext context;
      context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(30)));
      v1::DetectResponse response;
      const grpc::Status status = stub->Detect(&context, request, &response);
      std::lock_guard<std::mutex> lock(mu);
      codes.push_back(status.error_code());
    });
  }
  for (std::thread& t : callers) t.join();
  const auto count = [&](grpc::StatusCode code) {
    return std::count(codes.begin(), codes.end(), code);
  };
  EXPECT_GE(count(grpc::StatusCode::OK), 1);
  EXPECT_GE(count(grpc::StatusCode::RESOURCE_EXHAUSTED), 1);
  EXPECT_EQ(count(grpc::StatusCode::OK) + count(grpc::StatusCode::RESOURCE_EXHAUSTED), 4);
}

TEST(PerceptionYoloServiceTest, ServesTheFixtureAndRefusesAWrongModelAtStartup) {
  const std::string data = LOSAE_SOURCE_DIR "/tests/perception/testdata/";
  absl::StatusOr<testing::RunningService> yolo = testing::StartService(
      LOSAE_PERCEPTION, {"--detector=yolo", "--model=" + data + "yolo_fixture.onnx",
                         "--class_names=" + data + "yolo_fixture.names"});
  ASSERT_TRUE(yolo.ok()) << yolo.status();
  auto stub = v1::PerceptionService::NewStub(
      grpc::CreateChannel(yolo->address(), grpc::InsecureChannelCredentials()));
  {
    grpc::ClientContext context;
    v1::ListLabelsResponse labels;
    ASSERT_TRUE(stub->ListLabels(&context, {}, &labels).ok());
    EXPECT_EQ(labels.detector(), "yolo");
    EXPECT_EQ(labels.labels_size(), 3);
  }
  v1::DetectRequest request;
  const cv::Mat gray(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  request.mutable_image()->set_format(v1::IMAGE_FORMAT_PNG);
  request.mutable_image()->set_data(perception::EncodePng(gray));
  grpc::ClientContext context;
  v1::DetectResponse response;
  ASSERT_TRUE(stub->Detect(&context, request, &response).ok());
  ASSERT_EQ(response.detections_size(), 4);
  EXPECT_EQ(response.detections(0).label(), "bucket");
  EXPECT_NEAR(response.detections(0).box().x_min(), 150, 1e-3);
  EXPECT_EQ(response.detections(0).marker_id(), -1);

  const testing::CommandResult wrong = testing::RunCommand(
      {LOSAE_PERCEPTION, "--port=0", "--detector=yolo", "--model=" + data + "yolo_wrong_shape.onnx",
       "--class_names=" + data + "yolo_fixture.names"});
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_THAT(wrong.output, HasSubstr("[1, 56]"));
  const testing::CommandResult no_map = testing::RunCommand({LOSAE_PERCEPTION, "--port=0"});
  EXPECT_EQ(no_map.exit_code, 2);
  EXPECT_THAT(no_map.output, HasSubstr("--label_map"));
}

}  // namespace
}  // namespace losae
