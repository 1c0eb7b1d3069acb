#include "services/perception/core/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "absl/strings/str_cat.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::perception {
namespace {

struct Size2 {
  int cols = 0;
  int rows = 0;
};

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

absl::Status CheckSide(const char* what, int64_t cols, int64_t rows) {
  if (cols <= 0 || rows <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": image size ", cols, "×", rows, " is empty or negative"));
  }
  if (cols > kMaxImageSide || rows > kMaxImageSide) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": image is ", cols, "×", rows,
                                                   "; at most ", kMaxImageSide,
                                                   " pixels a side are accepted"));
  }
  return absl::OkStatus();
}

// PNG: the signature, IHDR's size, and the IEND chunk last (a truncated file has none).
absl::StatusOr<Size2> PngSize(absl::string_view data) {
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static constexpr unsigned char kEnd[12] = {0,   0,   0,    0,    'I',  'E',
                                             'N', 'D', 0xae, 0x42, 0x60, 0x82};
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  if (data.size() < 33 || std::memcmp(p, kSignature, 8) != 0 ||
      std::memcmp(p + 12, "IHDR", 4) != 0) {
    return absl::InvalidArgumentError("image: not PNG data (no PNG signature and header)");
  }
  if (std::memcmp(p + data.size() - 12, kEnd, 12) != 0) {
    return absl::InvalidArgumentError("image: PNG data is truncated (no IEND chunk at the end)");
  }
  const uint32_t cols = BigEndian32(p + 16), rows = BigEndian32(p + 20);
  if (absl::Status s = CheckSide("PNG", cols, rows); !s.ok()) return s;
  return Size2{static_cast<int>(cols), static_cast<int>(rows)};
}

// JPEG: walk the segments to the frame header (SOFn) for the size; the data must end with EOI.
absl::StatusOr<Size2> JpegSize(absl::string_view data) {
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  const size_t n = data.size();
  if (n < 4 || p[0] != 0xff || p[1] != 0xd8) {
    return absl::InvalidArgumentError("image: not JPEG data (no start-of-image marker)");
  }
  size_t end = n;
  while (end > 2 && p[end - 1] == 0) --end;  // some encoders pad after EOI
  if (end < 4 || p[end - 2] != 0xff || p[end - 1] != 0xd9) {
    return absl::InvalidArgumentError("image: JPEG data is truncated (no end-of-image marker)");
  }
  size_t i = 2;
  while (i + 4 <= n) {
    if (p[i] != 0xff) return absl::InvalidArgumentError("image: corrupt JPEG segment structure");
    const unsigned char marker = p[i + 1];
    if (marker == 0xff) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) {
      i += 2;
      continue;
    }
    const size_t length = (size_t{p[i + 2]} << 8) | p[i + 3];
    if (length < 2 || i + 2 + length > n) {
      return absl::InvalidArgumentError("image: corrupt JPEG segment length");
    }
    const bool frame =
        marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (frame) {
      if (length < 8) return absl::InvalidArgumentError("image: corrupt JPEG frame header");
      const int rows = (p[i + 5] << 8) | p[i + 6];
      const int cols = (p[i + 7] << 8) | p[i + 8];
      if (absl::Status s = CheckSide("JPEG", cols, rows); !s.ok()) return s;
      return Size2{cols, rows};
    }
    if (marker == 0xda || marker == 0xd9) break;  // scan data before any frame header
    i += 2 + length;
  }
  return absl::InvalidArgumentError("image: JPEG data has no frame header");
}

absl::Status CheckDeclaredSize(const Size2& actual, int rows, int cols) {
  if ((rows != 0 && rows != actual.rows) || (cols != 0 && cols != actual.cols)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "image: declared ", cols, "×", rows, " but the data is ", actual.cols, "×", actual.rows));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckPixels(const char* what, int64_t cols, int64_t rows, int64_t max_pixels) {
  if (cols * rows > max_pixels) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": image is ", cols, "×", rows, " = ",
                                                   cols * rows, " pixels; at most ", max_pixels,
                                                   " are accepted (--max_image_pixels)"));
  }
  return absl::OkStatus();
}

absl::StatusOr<cv::Mat> DecodeImage(absl::string_view data, ImageFormat format, int rows, int cols,
                                    int64_t max_pixels) {
  if (data.empty()) return absl::InvalidArgumentError("image: no data");
  if (format == ImageFormat::kRawRgb) {
    if (absl::Status s = CheckSide("raw RGB", cols, rows); !s.ok()) return s;
    if (absl::Status s = CheckPixels("raw RGB", cols, rows, max_pixels); !s.ok()) return s;
    const size_t expected = static_cast<size_t>(rows) * static_cast<size_t>(cols) * 3;
    if (data.size() != expected) {
      return absl::InvalidArgumentError(absl::StrCat(
          "image: raw RGB of ", cols, "×", rows, " needs ", expected, " bytes, got ", data.size()));
    }
    cv::Mat rgb(rows, cols, CV_8UC3);
    std::memcpy(rgb.data, data.data(), expected);
    return rgb;
  }
  absl::StatusOr<Size2> size = format == ImageFormat::kPng ? PngSize(data) : JpegSize(data);
  if (!size.ok()) return size.status();
  if (absl::Status s = CheckDeclaredSize(*size, rows, cols); !s.ok()) return s;
  if (absl::Status s = CheckPixels(format == ImageFormat::kPng ? "PNG" : "JPEG", size->cols,
                                   size->rows, max_pixels);
      !s.ok()) {
    return s;
  }
  cv::Mat decoded;
  try {
    const cv::Mat buffer(1, static_cast<int>(data.size()), CV_8UC1, const_cast<char*>(data.data()));
    decoded = cv::imdecode(buffer, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("image: cannot decode: ", e.what()));
  }
  if (decoded.empty() || decoded.cols != size->cols || decoded.rows != size->rows) {
    return absl::InvalidArgumentError(format == ImageFormat::kPng
                                          ? "image: cannot decode the PNG data"
                                          : "image: cannot decode the JPEG data");
  }
  cv::Mat rgb;
  cv::cvtColor(decoded, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

absl::StatusOr<DepthImage> DecodeDepth(absl::string_view data, int rows, int cols, double scale) {
  if (absl::Status s = CheckSide("depth", cols, rows); !s.ok()) return s;
  if (!std::isfinite(scale) || scale < 0) {
    return absl::InvalidArgumentError(absl::StrCat("depth: scale must be positive, got ", scale));
  }
  const size_t expected = static_cast<size_t>(rows) * static_cast<size_t>(cols) * 2;
  if (data.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat("depth: ", cols, "×", rows, " needs ", expected,
                                                   " bytes (uint16), got ", data.size()));
  }
  DepthImage depth;
  depth.scale = scale == 0 ? 1000.0 : scale;
  depth.values.create(rows, cols, CV_16UC1);
  const auto* in = reinterpret_cast<const unsigned char*>(data.data());
  auto* out = depth.values.ptr<uint16_t>();
  for (size_t i = 0; i < static_cast<size_t>(rows) * static_cast<size_t>(cols); ++i) {
    out[i] = static_cast<uint16_t>(in[2 * i] | (in[2 * i + 1] << 8));
  }
  return depth;
}

std::string EncodePng(const cv::Mat& image) {
  cv::Mat bgr = image;
  if (image.type() == CV_8UC3) cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> bytes;
  cv::imencode(".png", bgr, bytes);
  return std::string(bytes.begin(), bytes.end());
}

std::string EncodeJpeg(const cv::Mat& rgb, int quality) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> bytes;
  cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return std::string(bytes.begin(), bytes.end());
}

namespace {

// `image` as a JPEG of at most `max_bytes`: lower quality first, then smaller.
absl::StatusOr<std::string> JpegWithin(cv::Mat image, size_t max_bytes, const char* what) {
  while (true) {
    for (int quality : {85, 70, 50, 30}) {
      std::string jpeg = EncodeJpeg(image, quality);
      if (jpeg.size() <= max_bytes) return jpeg;
    }
    if (image.cols < 16 || image.rows < 16) break;
    cv::Mat smaller;
    cv::resize(image, smaller, cv::Size(), 0.7, 0.7, cv::INTER_AREA);
    image = smaller;
  }
  return absl::InvalidArgumentError(
      absl::StrCat(what, " does not fit in ", max_bytes, " bytes even at 16 pixels"));
}

}  // namespace

absl::StatusOr<std::string> JpegCrop(const cv::Mat& rgb, const Box& box, size_t max_bytes) {
  if (rgb.empty() || !(box.area() > 0)) {
    return absl::InvalidArgumentError("nothing to crop: an empty image or box");
  }
  // Twice the box, and at least kMinCropSide a side where the image allows: a small thing far off
  // comes with what it stands beside, and is not a few pixels on a tablet.
  const double half_w = std::max(box.width(), kMinCropSide / 2.0);
  const double half_h = std::max(box.height(), kMinCropSide / 2.0);
  const double cx = (box.x_min + box.x_max) / 2, cy = (box.y_min + box.y_max) / 2;
  const int x0 = std::clamp(static_cast<int>(std::floor(cx - half_w)), 0, rgb.cols - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(cy - half_h)), 0, rgb.rows - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(cx + half_w)), x0 + 1, rgb.cols);
  const int y1 = std::clamp(static_cast<int>(std::ceil(cy + half_h)), y0 + 1, rgb.rows);
  return JpegWithin(rgb(cv::Rect(x0, y0, x1 - x0, y1 - y0)).clone(), max_bytes, "a crop");
}

absl::StatusOr<std::string> JpegInContext(const cv::Mat& rgb, const Box& box, size_t max_bytes) {
  if (rgb.empty() || !(box.area() > 0)) {
    return absl::InvalidArgumentError("nothing to show: an empty image or box");
  }
  cv::Mat view;
  const double scale = std::min(1.0, static_cast<double>(kContextWidth) / rgb.cols);
  cv::resize(rgb, view, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  // The box in a colour that stands out on a farm (magenta, the image is RGB), a little outside
  // the thing so that its edges stay visible.
  const int thickness = std::max(2, view.cols / 200);
  const cv::Point a(static_cast<int>(box.x_min * scale) - thickness,
                    static_cast<int>(box.y_min * scale) - thickness);
  const cv::Point b(static_cast<int>(std::ceil(box.x_max * scale)) + thickness,
                    static_cast<int>(std::ceil(box.y_max * scale)) + thickness);
  cv::rectangle(view, a, b, cv::Scalar(255, 0, 255), thickness, cv::LINE_AA);
  return JpegWithin(view, max_bytes, "a view of the frame");
}

std::string EncodeDepth(const cv::Mat& depth_u16) {
  std::string out(depth_u16.total() * 2, '\0');
  const cv::Mat continuous = depth_u16.isContinuous() ? depth_u16 : depth_u16.clone();
  const auto* in = continuous.ptr<uint16_t>();
  for (size_t i = 0; i < continuous.total(); ++i) {
    out[2 * i] = static_cast<char>(in[i] & 0xff);
    out[2 * i + 1] = static_cast<char>(in[i] >> 8);
  }
  return out;
}

}  // namespace losae::perception
