// libFuzzer: the image bytes a caller sends perception (JPEG, PNG, raw RGB, 16-bit depth), with the
// header checks that keep a decoder from allocating without bound; and the crop of a find.
#include <cstddef>
#include <cstdint>
#include <string>

#include "services/perception/core/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  // The first bytes choose the format and the declared size; the rest is the payload.
  const int format = data[0] % 4;
  const int rows = data[1] % 64, cols = data[2] % 64;
  const absl::string_view payload(reinterpret_cast<const char*>(data) + 3, size - 3);
  constexpr int64_t kMaxPixels = 1024 * 1024;  // what a small service would allow
  using losae::perception::ImageFormat;
  if (format == 3) {
    (void)losae::perception::DecodeDepth(payload, rows, cols, data[1]);
    return 0;
  }
  const ImageFormat f = format == 0 ? ImageFormat::kJpeg
                        : format == 1 ? ImageFormat::kPng
                                      : ImageFormat::kRawRgb;
  absl::StatusOr<cv::Mat> image = losae::perception::DecodeImage(payload, f, rows, cols, kMaxPixels);
  if (image.ok() && !image->empty()) {
    const losae::perception::Box box{1, 1, 1.0 + image->cols / 2, 1.0 + image->rows / 2};
    (void)losae::perception::JpegCrop(*image, box, 4096);
  }
  return 0;
}
