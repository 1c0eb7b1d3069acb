// Decoding of the images a caller sends: JPEG, PNG or raw RGB, and aligned 16-bit depth. Every
// byte string is checked before OpenCV sees it (sizes from the headers, truncation), so no input
// can make a decoder allocate without bound or crash the service.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_IMAGE_IO_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_IMAGE_IO_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "opencv2/core.hpp"
#include "services/perception/core/types.h"

namespace losae::perception {

enum class ImageFormat { kJpeg, kPng, kRawRgb };

constexpr int kMaxImageSide = 8192;

// An RGB image (CV_8UC3). `rows` and `cols` are required for raw data; for JPEG and PNG they are
// optional (0) and, when given, must match the encoded size.
absl::StatusOr<cv::Mat> DecodeImage(absl::string_view data, ImageFormat format, int rows, int cols);

// Little-endian uint16 depth of rows × cols; `scale` values per metre (0 means 1000).
absl::StatusOr<DepthImage> DecodeDepth(absl::string_view data, int rows, int cols, double scale);

// Encoders for the responses and the CLI (RGB input; PNG keeps depth exact).
std::string EncodePng(const cv::Mat& image);
std::string EncodeJpeg(const cv::Mat& rgb, int quality = 90);
std::string EncodeDepth(const cv::Mat& depth_u16);

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_IMAGE_IO_H_
