#include "services/perception/core/segmentation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "absl/strings/str_cat.h"
#include "opencv2/imgproc.hpp"

namespace losae::perception {

absl::Status SegmentationConfig::Validate() const {
  if (absl::Status s = depth.Validate(); !s.ok()) return s;
  if (!(context_margin >= 0 && context_margin <= 2)) {
    return absl::InvalidArgumentError("segmentation: context_margin must be in [0, 2]");
  }
  if (grabcut_iterations < 0 || grabcut_iterations > 20) {
    return absl::InvalidArgumentError("segmentation: grabcut_iterations must be in 0..20");
  }
  if (grabcut_max_pixels < 64 * 64)
    return absl::InvalidArgumentError("segmentation: grabcut_max_pixels too small");
  if (max_points < 1)
    return absl::InvalidArgumentError("segmentation: max_points must be positive");
  return absl::OkStatus();
}

absl::StatusOr<Segmentation> Segment(const cv::Mat& rgb, const Box& box, const CameraView& view,
                                     const SegmentationConfig& config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (absl::Status s = view.intrinsics.Validate(); !s.ok()) return s;
  if (rgb.empty() || rgb.type() != CV_8UC3)
    return absl::InvalidArgumentError("segmentation: expected an RGB image");
  if (view.depth.empty() || view.depth.values.size() != rgb.size()) {
    return absl::InvalidArgumentError(
        "segmentation: the depth image must be aligned with the image");
  }
  absl::StatusOr<double> seed = SeedDepth(box, view.depth, cv::Mat(), config.depth);
  if (!seed.ok()) return seed.status();
  const double tolerance = config.depth.depth_tolerance_m;
  const cv::Rect inside = box.PixelRect(rgb.cols, rgb.rows);
  // Small (distant) objects need a wider margin for the background to have enough samples.
  const double margin =
      std::max(config.context_margin,
               config.min_context_px / std::max(1.0, std::min(box.width(), box.height())));
  const cv::Rect roi = box.Expanded(margin, rgb.cols, rgb.rows).PixelRect(rgb.cols, rgb.rows);

  // Seeds from depth: at the object's depth is probably the object (in the box's middle, surely);
  // far off its depth is surely not. What depth cannot tell apart is the object and the surface it
  // stands on: with the camera pose, that surface is found by height and excluded, and the rest at
  // the object's depth is taken as the object; without it, colour has to decide.
  const double shrink = (1 - config.depth.inner_fraction) / 2;
  const cv::Rect core = Box{box.x_min + box.width() * shrink, box.y_min + box.height() * shrink,
                            box.x_max - box.width() * shrink, box.y_max - box.height() * shrink}
                            .PixelRect(rgb.cols, rgb.rows);
  const std::optional<double> support = SupportHeight(box, view, *seed, config.depth, margin);
  cv::Mat depth_match(roi.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat seeds(roi.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  int probable = 0;
  for (int r = 0; r < roi.height; ++r) {
    const auto* d = view.depth.values.ptr<uint16_t>(roi.y + r);
    for (int c = 0; c < roi.width; ++c) {
      const int col = roi.x + c, row = roi.y + r;
      const uint16_t raw = d[col];
      uint8_t label;
      if (raw == 0) {
        label = cv::GC_PR_BGD;  // a hole: let colour decide
      } else {
        const double off = std::abs(raw / view.depth.scale - *seed);
        const bool on_support =
            support.has_value() &&
            std::abs(PixelHeight(view, row, col) - *support) < config.depth.support_band_m;
        if (off <= tolerance) {
          depth_match.at<uint8_t>(r, c) = 255;
          if (on_support) {
            label = cv::GC_PR_BGD;  // the ground, or the object's foot: colour decides
          } else {
            label = support.has_value() || core.contains({col, row}) ? cv::GC_FGD : cv::GC_PR_FGD;
            if (inside.contains({col, row})) ++probable;
          }
        } else {
          label = off <= 2 * tolerance ? cv::GC_PR_BGD : cv::GC_BGD;
        }
      }
      seeds.at<uint8_t>(r, c) = label;
    }
  }
  if (probable == 0) return absl::NotFoundError("no pixel in the box is at the object's depth");

  Segmentation out;
  cv::Mat foreground;  // in the region
  try {
    const double shrink =
        std::min(1.0, std::sqrt(static_cast<double>(config.grabcut_max_pixels) / roi.area()));
    cv::Mat small_rgb, small_seeds;
    cv::resize(rgb(roi), small_rgb, cv::Size(), shrink, shrink, cv::INTER_AREA);
    cv::resize(seeds, small_seeds, small_rgb.size(), 0, 0, cv::INTER_NEAREST);
    bool has_background = false;
    for (int r = 0; r < small_seeds.rows && !has_background; ++r) {
      const auto* s = small_seeds.ptr<uint8_t>(r);
      for (int c = 0; c < small_seeds.cols; ++c) {
        if (s[c] == cv::GC_BGD || s[c] == cv::GC_PR_BGD) {
          has_background = true;
          break;
        }
      }
    }
    if (config.grabcut_iterations > 0 && has_background) {
      cv::Mat background_model, foreground_model;
      cv::grabCut(small_rgb, small_seeds, cv::Rect(), background_model, foreground_model,
                  config.grabcut_iterations, cv::GC_INIT_WITH_MASK);
      cv::Mat small_fg = (small_seeds == cv::GC_FGD) | (small_seeds == cv::GC_PR_FGD);
      cv::resize(small_fg, foreground, roi.size(), 0, 0, cv::INTER_NEAREST);
      out.refined_by_grabcut = true;
    }
  } catch (const cv::Exception&) {
    out.refined_by_grabcut = false;  // e.g. too few samples for a colour model: depth alone
  }
  if (!out.refined_by_grabcut) {
    foreground = cv::Mat(roi.size(), CV_8UC1, cv::Scalar(0));
    depth_match(cv::Rect(inside.x - roi.x, inside.y - roi.y, inside.width, inside.height))
        .copyTo(
            foreground(cv::Rect(inside.x - roi.x, inside.y - roi.y, inside.width, inside.height)));
  }
  // Colour may not carry the object past a depth edge, and a hole is not a 3-D point.
  foreground &= depth_match;

  // The object is the connected piece that covers most of the box.
  cv::Mat components;
  const int count = cv::connectedComponents(foreground, components, 8, CV_32S);
  std::vector<int> in_box_area(static_cast<size_t>(count), 0);
  for (int r = inside.y - roi.y; r < inside.y - roi.y + inside.height; ++r) {
    const auto* label = components.ptr<int>(r);
    for (int c = inside.x - roi.x; c < inside.x - roi.x + inside.width; ++c) {
      if (label[c] > 0) ++in_box_area[static_cast<size_t>(label[c])];
    }
  }
  const int keep = static_cast<int>(std::max_element(in_box_area.begin(), in_box_area.end()) -
                                    in_box_area.begin());
  if (keep == 0 || in_box_area[static_cast<size_t>(keep)] == 0) {
    return absl::NotFoundError("segmentation found no object pixels in the box");
  }
  out.mask = cv::Mat(rgb.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat region_mask = components == keep;
  region_mask.copyTo(out.mask(roi));
  out.mask_pixels = cv::countNonZero(region_mask);

  const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(
                                     static_cast<double>(out.mask_pixels) / config.max_points))));
  geometry::Vec3 sum;
  for (int r = roi.y; r < roi.y + roi.height; r += stride) {
    const auto* m = out.mask.ptr<uint8_t>(r);
    const auto* d = view.depth.values.ptr<uint16_t>(r);
    for (int c = roi.x; c < roi.x + roi.width; c += stride) {
      if (m[c] == 0) continue;
      const geometry::Vec3 p =
          view.intrinsics.BackProject(c + 0.5, r + 0.5, d[c] / view.depth.scale);
      out.points_camera.push_back(p);
      sum = {sum.x + p.x, sum.y + p.y, sum.z + p.z};
    }
  }
  const double n = static_cast<double>(out.points_camera.size());
  if (n > 0) out.centroid_camera = {sum.x / n, sum.y / n, sum.z / n};
  return out;
}

}  // namespace losae::perception
