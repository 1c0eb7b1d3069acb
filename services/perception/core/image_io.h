// Decoding of the images a caller sends: JPEG, PNG or raw RGB, and aligned 16-bit depth. Every
// byte string is checked before OpenCV sees it (sizes from the headers, truncation), so no input
// can make a decoder allocate without bound or crash the service.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_IMAGE_IO_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_IMAGE_IO_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "opencv2/core.hpp"
#include "services/perception/core/types.h"

namespace losae::perception {

enum class ImageFormat { kJpeg, kPng, kRawRgb };

constexpr int kMaxImageSide = 8192;
// What decoding may allocate, in pixels (a small PNG can declare 8192 × 8192: 5.6 s of CPU and
// 200 MB to decode). Callers pass their own cap; this is the default.
constexpr int64_t kDefaultMaxImagePixels = 4096LL * 4096LL;

// An RGB image (CV_8UC3). `rows` and `cols` are required for raw data; for JPEG and PNG they are
// optional (0) and, when given, must match the encoded size. An image of more than `max_pixels`
// is refused from its header, before anything is decoded.
absl::StatusOr<cv::Mat> DecodeImage(absl::string_view data, ImageFormat format, int rows, int cols,
                                    int64_t max_pixels = kDefaultMaxImagePixels);

// Little-endian uint16 depth of rows × cols; `scale` values per metre (0 means 1000).
absl::StatusOr<DepthImage> DecodeDepth(absl::string_view data, int rows, int cols, double scale);

// Encoders for the responses and the CLI (RGB input; PNG keeps depth exact).
std::string EncodePng(const cv::Mat& image);
std::string EncodeJpeg(const cv::Mat& rgb, int quality = 90);
std::string EncodeDepth(const cv::Mat& depth_u16);

// A JPEG of the region around `box` (twice its size, at least kMinCropSide a side, clipped to the
// image) of at most `max_bytes`: the quality drops, then the crop shrinks, until it fits.
// INVALID_ARGUMENT for an empty box or a budget too small for even a tiny picture.
absl::StatusOr<std::string> JpegCrop(const cv::Mat& rgb, const Box& box, size_t max_bytes);
// The whole frame around `box`, for a worker to see where the thing is: at most kContextWidth
// pixels wide, the box outlined, a JPEG within `max_bytes` (INVALID_ARGUMENT when none fits).
absl::StatusOr<std::string> JpegInContext(const cv::Mat& rgb, const Box& box, size_t max_bytes);
inline constexpr int kMinCropSide = 160;
inline constexpr int kContextWidth = 640;

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_IMAGE_IO_H_
