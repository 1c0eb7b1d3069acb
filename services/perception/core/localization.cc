#include "services/perception/core/localization.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "absl/strings/str_cat.h"

namespace losae::perception {
namespace {

double Median(std::vector<double>* values) {
  auto mid = values->begin() + static_cast<std::ptrdiff_t>(values->size() / 2);
  std::nth_element(values->begin(), mid, values->end());
  return *mid;
}

absl::Status CheckInputs(const Box& box, const DepthImage& depth, const cv::Mat& mask) {
  if (depth.empty() || depth.values.type() != CV_16UC1) {
    return absl::InvalidArgumentError("localisation needs an aligned 16-bit depth image");
  }
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != depth.values.size())) {
    return absl::InvalidArgumentError("mask must be 8-bit and the depth image's size");
  }
  return box.ValidateIn(depth.values.cols, depth.values.rows);
}

// Valid depths (metres) of the pixels in `rect` that the mask admits.
std::vector<double> DepthsIn(const cv::Rect& rect, const DepthImage& depth, const cv::Mat& mask,
                             const LocalizationConfig& config) {
  std::vector<double> out;
  for (int r = rect.y; r < rect.y + rect.height; ++r) {
    const auto* d = depth.values.ptr<uint16_t>(r);
    const auto* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(r);
    for (int c = rect.x; c < rect.x + rect.width; ++c) {
      if (d[c] == 0 || (m != nullptr && m[c] == 0)) continue;
      const double z = d[c] / depth.scale;
      if (z >= config.min_depth_m && z <= config.max_depth_m) out.push_back(z);
    }
  }
  return out;
}

}  // namespace

absl::Status LocalizationConfig::Validate() const {
  if (!(inner_fraction > 0 && inner_fraction <= 1)) {
    return absl::InvalidArgumentError("localisation: inner_fraction must be in (0, 1]");
  }
  if (!(depth_tolerance_m > 0))
    return absl::InvalidArgumentError("localisation: depth_tolerance_m must be positive");
  if (!(min_depth_m >= 0 && max_depth_m > min_depth_m)) {
    return absl::InvalidArgumentError("localisation: need 0 <= min_depth_m < max_depth_m");
  }
  if (min_points < 1)
    return absl::InvalidArgumentError("localisation: min_points must be at least 1");
  if (!(inlier_radius_m > 0))
    return absl::InvalidArgumentError("localisation: inlier_radius_m must be positive");
  if (!(support_band_m >= 0 && support_band_m < 0.5)) {
    return absl::InvalidArgumentError("localisation: support_band_m must be in [0, 0.5)");
  }
  if (!(support_context >= 0 && support_context <= 2)) {
    return absl::InvalidArgumentError("localisation: support_context must be in [0, 2]");
  }
  return absl::OkStatus();
}

absl::StatusOr<double> SeedDepth(const Box& box, const DepthImage& depth, const cv::Mat& mask,
                                 const LocalizationConfig& config) {
  if (absl::Status s = CheckInputs(box, depth, mask); !s.ok()) return s;
  const int cols = depth.values.cols, rows = depth.values.rows;
  const double shrink = (1 - config.inner_fraction) / 2;
  const Box inner = {box.x_min + box.width() * shrink, box.y_min + box.height() * shrink,
                     box.x_max - box.width() * shrink, box.y_max - box.height() * shrink};
  std::vector<double> depths = DepthsIn(inner.PixelRect(cols, rows), depth, mask, config);
  if (depths.empty()) depths = DepthsIn(box.PixelRect(cols, rows), depth, mask, config);
  if (depths.empty()) {
    return absl::NotFoundError("no depth readings inside the box (a hole, or out of range)");
  }
  // The densest window of one tolerance: a histogram of half-tolerance bins summed in threes.
  const double bin = config.depth_tolerance_m / 2;
  const double lo = *std::min_element(depths.begin(), depths.end());
  const double hi = *std::max_element(depths.begin(), depths.end());
  const size_t bins = static_cast<size_t>((hi - lo) / bin) + 1;
  std::vector<int> histogram(bins, 0);
  for (double z : depths) ++histogram[std::min(bins - 1, static_cast<size_t>((z - lo) / bin))];
  size_t best = 0;
  int best_count = -1;
  for (size_t i = 0; i < bins; ++i) {
    const int count =
        histogram[i] + (i > 0 ? histogram[i - 1] : 0) + (i + 1 < bins ? histogram[i + 1] : 0);
    if (count > best_count) {
      best_count = count;
      best = i;
    }
  }
  const double mode = lo + (static_cast<double>(best) + 0.5) * bin;
  std::vector<double> cluster;
  for (double z : depths) {
    if (std::abs(z - mode) <= config.depth_tolerance_m) cluster.push_back(z);
  }
  return Median(&cluster);
}

double PixelHeight(const CameraView& view, int row, int col) {
  const double z = view.depth.MetresAt(row, col);
  return view.map_T_camera->Apply(view.intrinsics.BackProject(col + 0.5, row + 0.5, z)).z;
}

std::optional<double> SupportHeight(const Box& box, const CameraView& view, double seed_depth,
                                    const LocalizationConfig& config, double context_fraction) {
  if (!view.map_T_camera.has_value()) return std::nullopt;
  const int cols = view.depth.values.cols, rows = view.depth.values.rows;
  const cv::Rect inside = box.PixelRect(cols, rows);
  // The object's own height from the box's middle, where the seed depth came from: the rim of a
  // loose box is often the very ground we are looking for.
  const double shrink = (1 - config.inner_fraction) / 2;
  const cv::Rect middle = Box{box.x_min + box.width() * shrink, box.y_min + box.height() * shrink,
                              box.x_max - box.width() * shrink, box.y_max - box.height() * shrink}
                              .PixelRect(cols, rows);
  const cv::Rect region = box.Expanded(context_fraction, cols, rows).PixelRect(cols, rows);
  std::map<long, int> around;  // centimetre bins
  std::vector<double> object;
  for (int r = region.y; r < region.y + region.height; ++r) {
    const auto* d = view.depth.values.ptr<uint16_t>(r);
    for (int c = region.x; c < region.x + region.width; ++c) {
      if (d[c] == 0) continue;
      const double h = PixelHeight(view, r, c);
      if (!inside.contains({c, r})) {
        ++around[std::lround(h * 100)];
      } else if (middle.contains({c, r}) &&
                 std::abs(d[c] / view.depth.scale - seed_depth) <= config.depth_tolerance_m) {
        object.push_back(h);
      }
    }
  }
  if (object.empty()) return std::nullopt;
  const double object_median = Median(&object);
  std::optional<double> support;
  int support_count = 0;
  for (const auto& [bin, count] : around) {
    if (bin / 100.0 < object_median - 0.03 && count > support_count) {
      support = bin / 100.0;
      support_count = count;
    }
  }
  return support;
}

absl::StatusOr<Localization> Localize(const Box& box, const CameraView& view,
                                      const LocalizationConfig& config, const cv::Mat& mask) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (absl::Status s = view.intrinsics.Validate(); !s.ok()) return s;
  absl::StatusOr<double> seed = SeedDepth(box, view.depth, mask, config);
  if (!seed.ok()) return seed.status();
  const cv::Rect rect = box.PixelRect(view.depth.values.cols, view.depth.values.rows);
  const std::optional<double> support =
      SupportHeight(box, view, *seed, config, config.support_context);
  std::vector<double> xs, ys, zs;
  for (int r = rect.y; r < rect.y + rect.height; ++r) {
    const auto* d = view.depth.values.ptr<uint16_t>(r);
    const auto* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(r);
    for (int c = rect.x; c < rect.x + rect.width; ++c) {
      if (d[c] == 0 || (m != nullptr && m[c] == 0)) continue;
      const double z = d[c] / view.depth.scale;
      if (std::abs(z - *seed) > config.depth_tolerance_m) continue;
      if (support.has_value() &&
          std::abs(PixelHeight(view, r, c) - *support) < config.support_band_m) {
        continue;  // the ground (or table) around the object's foot
      }
      const geometry::Vec3 p = view.intrinsics.BackProject(c + 0.5, r + 0.5, z);
      xs.push_back(p.x);
      ys.push_back(p.y);
      zs.push_back(p.z);
    }
  }
  if (static_cast<int>(xs.size()) < config.min_points) {
    return absl::NotFoundError(absl::StrCat("only ", xs.size(),
                                            " foreground depth readings in the box (need ",
                                            config.min_points, ")"));
  }
  Localization out;
  out.points = static_cast<int>(xs.size());
  out.seed_depth_m = *seed;
  // The per-axis median is robust but biased on a visible surface that bends (the front and top
  // of a box); the mean of the points near it is not.
  std::vector<double> mx = xs, my = ys, mz = zs;
  const geometry::Vec3 median = {Median(&mx), Median(&my), Median(&mz)};
  geometry::Vec3 sum;
  int inliers = 0;
  const double r2 = config.inlier_radius_m * config.inlier_radius_m;
  for (size_t i = 0; i < xs.size(); ++i) {
    const double dx = xs[i] - median.x, dy = ys[i] - median.y, dz = zs[i] - median.z;
    if (dx * dx + dy * dy + dz * dz > r2) continue;
    sum = {sum.x + xs[i], sum.y + ys[i], sum.z + zs[i]};
    ++inliers;
  }
  out.camera =
      inliers > 0 ? geometry::Vec3{sum.x / inliers, sum.y / inliers, sum.z / inliers} : median;
  if (view.map_T_camera.has_value()) out.map = view.map_T_camera->Apply(out.camera);
  return out;
}

}  // namespace losae::perception
