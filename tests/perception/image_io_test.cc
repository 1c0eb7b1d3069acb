#include "services/perception/core/image_io.h"

#include "gtest/gtest.h"
#include "opencv2/core.hpp"

namespace losae::perception {
namespace {

cv::Mat Noise(int rows, int cols) {
  cv::Mat rgb(rows, cols, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);  // incompressible: the budget has to bite
  return rgb;
}

TEST(JpegCropTest, FitsTheBudgetAroundTheBox) {
  const cv::Mat image = Noise(480, 640);
  const Box box{300, 200, 400, 280};
  for (size_t budget : {size_t{64 * 1024}, size_t{8 * 1024}, size_t{2000}}) {
    absl::StatusOr<std::string> jpeg = JpegCrop(image, box, budget);
    ASSERT_TRUE(jpeg.ok()) << budget << ": " << jpeg.status();
    EXPECT_LE(jpeg->size(), budget);
    absl::StatusOr<cv::Mat> decoded = DecodeImage(*jpeg, ImageFormat::kJpeg, 0, 0);
    ASSERT_TRUE(decoded.ok()) << decoded.status();
    // The box and half its size again on each side: 200 × 160 at most.
    EXPECT_LE(decoded->cols, 200);
    EXPECT_LE(decoded->rows, 160);
    if (budget == 64 * 1024) {
      EXPECT_EQ(decoded->cols, 200);  // no need to shrink
      EXPECT_EQ(decoded->rows, 160);
    }
  }
}

TEST(JpegCropTest, ClipsAtTheEdgeAndRefusesWhatCannotBe) {
  const cv::Mat image = Noise(120, 160);
  absl::StatusOr<std::string> corner = JpegCrop(image, Box{0, 0, 40, 30}, 64 * 1024);
  ASSERT_TRUE(corner.ok());
  // At least 160 a side about the box's centre (20): 0 .. 20 + 80.
  EXPECT_EQ(DecodeImage(*corner, ImageFormat::kJpeg, 0, 0)->cols, 100);
  EXPECT_FALSE(JpegCrop(image, Box{10, 10, 10, 40}, 64 * 1024).ok());   // empty box
  EXPECT_FALSE(JpegCrop(image, Box{10, 10, 50, 40}, 10).ok());          // no picture fits
  EXPECT_FALSE(JpegCrop(cv::Mat(), Box{0, 0, 1, 1}, 64 * 1024).ok());
}

// A thing far off (a 12 x 8 box) comes with its surroundings: 160 x 160 about it, not 24 x 16.
TEST(JpegCropTest, ASmallThingComesWithWhatItStandsBeside) {
  const cv::Mat image = Noise(480, 640);
  absl::StatusOr<std::string> jpeg = JpegCrop(image, Box{300, 200, 312, 208}, 64 * 1024);
  ASSERT_TRUE(jpeg.ok()) << jpeg.status();
  absl::StatusOr<cv::Mat> decoded = DecodeImage(*jpeg, ImageFormat::kJpeg, 0, 0);
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(decoded->cols, 160);
  EXPECT_EQ(decoded->rows, 160);
}

// The wider view: the whole frame, at most 640 wide, the box outlined in magenta, in the budget.
TEST(JpegInContextTest, TheWholeFrameWithTheBoxOutlined) {
  cv::Mat image(960, 1280, CV_8UC3, cv::Scalar(90, 140, 60));
  const Box box{600, 400, 700, 480};
  absl::StatusOr<std::string> jpeg = JpegInContext(image, box, 64 * 1024);
  ASSERT_TRUE(jpeg.ok()) << jpeg.status();
  EXPECT_LE(jpeg->size(), 64u * 1024);
  absl::StatusOr<cv::Mat> decoded = DecodeImage(*jpeg, ImageFormat::kJpeg, 0, 0);
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(decoded->cols, 640);
  EXPECT_EQ(decoded->rows, 480);
  // The outline just outside the box (halved: 300..350 x 200..240), magenta; inside, the field.
  const cv::Vec3b edge = decoded->at<cv::Vec3b>(220, 297);
  EXPECT_GT(edge[0], 200);
  EXPECT_LT(edge[1], 80);
  EXPECT_GT(edge[2], 200);
  const cv::Vec3b inside = decoded->at<cv::Vec3b>(220, 325);
  EXPECT_NEAR(inside[1], 140, 12);
  EXPECT_FALSE(JpegInContext(image, Box{10, 10, 10, 40}, 64 * 1024).ok());
  EXPECT_FALSE(JpegInContext(image, box, 10).ok());
}

}  // namespace
}  // namespace losae::perception
