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
  EXPECT_EQ(DecodeImage(*corner, ImageFormat::kJpeg, 0, 0)->cols, 60);  // 0 .. 40 + 20
  EXPECT_FALSE(JpegCrop(image, Box{10, 10, 10, 40}, 64 * 1024).ok());   // empty box
  EXPECT_FALSE(JpegCrop(image, Box{10, 10, 50, 40}, 10).ok());          // no picture fits
  EXPECT_FALSE(JpegCrop(cv::Mat(), Box{0, 0, 1, 1}, 64 * 1024).ok());
}

}  // namespace
}  // namespace losae::perception
