#include "services/perception/core/grasp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "Eigen/Dense"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace losae::perception {
namespace {

using Eigen::Vector3d;

Vector3d ToEigen(const geometry::Vec3& v) { return {v.x, v.y, v.z}; }
geometry::Vec3 FromEigen(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

double Percentile(std::vector<double> values, double percent) {
  const double rank = percent / 100.0 * static_cast<double>(values.size() - 1);
  const size_t k = static_cast<size_t>(std::lround(rank));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// The trimmed extent of the points along a unit direction.
double Width(const std::vector<Vector3d>& points, const Vector3d& dir, double trim) {
  std::vector<double> along;
  along.reserve(points.size());
  for (const Vector3d& p : points) along.push_back(p.dot(dir));
  return Percentile(along, 100 - trim) - Percentile(along, trim);
}

}  // namespace

absl::Status GripperConfig::Validate() const {
  if (!(max_opening_m > 0 && max_opening_m < 1)) {
    return absl::InvalidArgumentError("gripper: max_opening_m must be in (0, 1) metres");
  }
  if (!(clearance_m >= 0 && 2 * clearance_m < max_opening_m)) {
    return absl::InvalidArgumentError(
        "gripper: clearance_m must be non-negative and leave an opening");
  }
  if (!(min_width_m >= 0 && min_width_m < max_opening_m)) {
    return absl::InvalidArgumentError("gripper: min_width_m must be in [0, max_opening_m)");
  }
  if (min_points < 3) return absl::InvalidArgumentError("gripper: min_points must be at least 3");
  if (!(trim_percentile >= 0 && trim_percentile < 25)) {
    return absl::InvalidArgumentError("gripper: trim_percentile must be in [0, 25)");
  }
  if (!(side_factor > 0 && side_factor <= 1))
    return absl::InvalidArgumentError("gripper: side_factor must be in (0, 1]");
  return absl::OkStatus();
}

GraspResult ProposeGrasp(const std::vector<geometry::Vec3>& points_in, const geometry::Vec3& up_in,
                         const geometry::Vec3& view_in, const GripperConfig& config) {
  GraspResult result;
  if (static_cast<int>(points_in.size()) < config.min_points) {
    result.rejection_reason = absl::StrCat("only ", points_in.size(),
                                           " points on the object (need ", config.min_points, ")");
    return result;
  }
  std::vector<Vector3d> points;
  points.reserve(points_in.size());
  Vector3d mean = Vector3d::Zero();
  for (const geometry::Vec3& p : points_in) {
    points.push_back(ToEigen(p));
    mean += points.back();
  }
  mean /= static_cast<double>(points.size());
  result.centre = FromEigen(mean);

  const Vector3d up = ToEigen(up_in).normalized();
  // The horizontal plane's principal axes: the cloud's footprint seen from above.
  const Vector3d any = std::abs(up.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d e1 = (any - any.dot(up) * up).normalized();
  const Vector3d e2 = up.cross(e1);
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Vector3d& p : points) {
    const Eigen::Vector2d q((p - mean).dot(e1), (p - mean).dot(e2));
    covariance += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance);
  const Eigen::Vector2d minor2 = solver.eigenvectors().col(0);  // ascending eigenvalues
  const Eigen::Vector2d major2 = solver.eigenvectors().col(1);
  const Vector3d minor = (minor2.x() * e1 + minor2.y() * e2).normalized();
  const Vector3d major = (major2.x() * e1 + major2.y() * e2).normalized();

  Vector3d view_h = ToEigen(view_in) - ToEigen(view_in).dot(up) * up;
  if (view_h.norm() < 1e-6) view_h = major;  // looking straight down: approach along the major axis
  view_h.normalize();

  const Vector3d down = -up;
  struct Option {
    const char* approach;
    Vector3d approach_dir;
    Vector3d closing;
    double factor;
  };
  const Option options[] = {
      {"top", down, minor, 1.0},
      {"top", down, major, 1.0},
      {"side", view_h, up.cross(view_h).normalized(), config.side_factor},
      {"side", view_h, up, config.side_factor},
  };
  const double usable = config.max_opening_m - 2 * config.clearance_m;
  // The narrowest axis thick enough to hold, and the thickest of those too thin, for the reason.
  double narrowest = std::numeric_limits<double>::infinity();
  double thickest_thin = 0;
  for (const Option& option : options) {
    GraspCandidate c;
    c.approach = option.approach;
    c.approach_dir = FromEigen(option.approach_dir);
    c.closing_dir = FromEigen(option.closing);
    c.width = Width(points, option.closing, config.trim_percentile);
    if (c.width >= config.min_width_m) {
      narrowest = std::min(narrowest, c.width);
    } else {
      thickest_thin = std::max(thickest_thin, c.width);
    }
    c.feasible = c.width >= config.min_width_m && c.width <= usable;
    c.quality = c.feasible ? (1 - c.width / config.max_opening_m) * option.factor : 0;
    result.candidates.push_back(c);
    if (c.feasible && (!result.found || c.quality > result.best.quality)) {
      result.best = c;
      result.found = true;
    }
  }
  if (!result.found) {
    if (std::isfinite(narrowest)) {
      result.rejection_reason = absl::StrFormat(
          "too wide: %.3f m across its narrowest graspable axis; the gripper takes %.3f m "
          "(%.3f m opening less clearance)",
          narrowest, usable, config.max_opening_m);
    } else {
      result.rejection_reason =
          absl::StrFormat("too thin: %.4f m across; the gripper needs at least %.4f m",
                          thickest_thin, config.min_width_m);
    }
  }
  return result;
}

geometry::Se3 GraspPose(const GraspResult& grasp) {
  const Vector3d x = ToEigen(grasp.best.approach_dir).normalized();
  const Vector3d y = ToEigen(grasp.best.closing_dir).normalized();
  const Vector3d z = x.cross(y);
  return geometry::Se3::FromMatrix(grasp.centre,
                                   {x.x(), y.x(), z.x(), x.y(), y.y(), z.y(), x.z(), y.z(), z.z()});
}

cv::Point2d GraspPixel(const geometry::Vec3& centre_camera, const Intrinsics& intrinsics,
                       const cv::Mat& mask) {
  double u = 0, v = 0;
  if (!intrinsics.Project(centre_camera, &u, &v)) return {-1, -1};
  if (mask.empty()) return {u, v};
  // Compared as doubles first: a centre near the camera plane projects far beyond any int.
  if (u >= 0 && v >= 0 && u < mask.cols && v < mask.rows &&
      mask.at<uint8_t>(static_cast<int>(v), static_cast<int>(u)) != 0) {
    return {u, v};
  }
  double best = std::numeric_limits<double>::infinity();
  cv::Point2d nearest(u, v);
  for (int r = 0; r < mask.rows; ++r) {
    const auto* m = mask.ptr<uint8_t>(r);
    for (int c = 0; c < mask.cols; ++c) {
      if (m[c] == 0) continue;
      const double d = std::hypot(c + 0.5 - u, r + 0.5 - v);  // squares of 1e200 overflow
      if (d < best) {
        best = d;
        nearest = {c + 0.5, r + 0.5};
      }
    }
  }
  return nearest;
}

}  // namespace losae::perception
