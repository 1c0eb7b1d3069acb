#include "services/perception/core/types.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace losae::perception {

absl::Status Intrinsics::Validate() const {
  for (double v : {fx, fy, cx, cy}) {
    if (!std::isfinite(v)) return absl::InvalidArgumentError("intrinsics: non-finite value");
  }
  if (fx <= 0 || fy <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("intrinsics: focal lengths must be positive (fx=", fx, ", fy=", fy, ")"));
  }
  return absl::OkStatus();
}

geometry::Vec3 Intrinsics::BackProject(double u, double v, double z) const {
  return {(u - cx) / fx * z, (v - cy) / fy * z, z};
}

bool Intrinsics::Project(const geometry::Vec3& p, double* u, double* v) const {
  if (p.z <= 1e-9) return false;
  *u = fx * p.x / p.z + cx;
  *v = fy * p.y / p.z + cy;
  return true;
}

absl::Status Box::ValidateIn(int cols, int rows) const {
  for (double v : {x_min, y_min, x_max, y_max}) {
    if (!std::isfinite(v)) return absl::InvalidArgumentError("box: non-finite coordinate");
  }
  if (x_max <= x_min || y_max <= y_min) {
    return absl::InvalidArgumentError(
        absl::StrCat("box: empty (x ", x_min, "..", x_max, ", y ", y_min, "..", y_max, ")"));
  }
  if (x_min < 0 || y_min < 0 || x_max > cols || y_max > rows) {
    return absl::InvalidArgumentError(absl::StrCat("box (x ", x_min, "..", x_max, ", y ", y_min,
                                                   "..", y_max, ") is outside the ", cols, "×",
                                                   rows, " image"));
  }
  return absl::OkStatus();
}

cv::Rect Box::PixelRect(int cols, int rows) const {
  const int x0 = std::clamp(static_cast<int>(std::floor(x_min)), 0, cols);
  const int y0 = std::clamp(static_cast<int>(std::floor(y_min)), 0, rows);
  const int x1 = std::clamp(static_cast<int>(std::ceil(x_max)), 0, cols);
  const int y1 = std::clamp(static_cast<int>(std::ceil(y_max)), 0, rows);
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

Box Box::Expanded(double fraction, int cols, int rows) const {
  const double dx = width() * fraction;
  const double dy = height() * fraction;
  return {std::max(0.0, x_min - dx), std::max(0.0, y_min - dy),
          std::min(static_cast<double>(cols), x_max + dx),
          std::min(static_cast<double>(rows), y_max + dy)};
}

double IntersectionOverUnion(const Box& a, const Box& b) {
  const Box inter = {std::max(a.x_min, b.x_min), std::max(a.y_min, b.y_min),
                     std::min(a.x_max, b.x_max), std::min(a.y_max, b.y_max)};
  const double i = inter.area();
  const double u = a.area() + b.area() - i;
  return u > 0 ? i / u : 0;
}

}  // namespace losae::perception
