#include "services/orchestrator/core/memory_update.h"

#include <cmath>

namespace losae::orchestrator {
namespace {

double Across(const geometry::Vec3& a, const geometry::Vec3& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

double Distance(const geometry::Vec3& a, const geometry::Vec3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

}  // namespace

absl::Status VisibilityConfig::Validate() const {
  if (!(min_range_m >= 0 && max_range_m > min_range_m && std::isfinite(max_range_m)))
    return absl::InvalidArgumentError("memory visibility: need 0 <= min range < max range");
  if (!(edge_margin >= 0 && edge_margin < 0.5))
    return absl::InvalidArgumentError("memory visibility: edge margin must be within [0, 0.5)");
  if (!(occlusion_tolerance_m >= 0 && std::isfinite(occlusion_tolerance_m)))
    return absl::InvalidArgumentError("memory visibility: occlusion tolerance must be >= 0");
  if (!(max_view_angle > 0 && max_view_angle <= M_PI) || frames_to_miss < 1)
    return absl::InvalidArgumentError(
        "memory visibility: the view angle must be within (0, pi] and frames_to_miss >= 1");
  if (!(match_radius_m > 0 && std::isfinite(match_radius_m)))
    return absl::InvalidArgumentError("memory visibility: match radius must be > 0");
  return absl::OkStatus();
}

bool ShouldShow(const VisibilityConfig& config, const FrameGeometry& frame,
                const geometry::Vec3& place, const std::optional<geometry::Vec3>& seen_from) {
  if (!(frame.fx > 0) || !(frame.fy > 0) || frame.width <= 0 || frame.height <= 0) return false;
  if (seen_from.has_value()) {
    const double before = std::atan2(seen_from->y - place.y, seen_from->x - place.x);
    const double now = std::atan2(frame.map_T_camera.t.y - place.y, frame.map_T_camera.t.x - place.x);
    if (std::abs(std::remainder(now - before, 2 * M_PI)) > config.max_view_angle) return false;
  }
  const geometry::Vec3 in_camera = frame.map_T_camera.Inverse().Apply(place);
  const double range = std::sqrt(in_camera.x * in_camera.x + in_camera.y * in_camera.y +
                                 in_camera.z * in_camera.z);
  if (!(in_camera.z > 0) || range < config.min_range_m || range > config.max_range_m) return false;
  const double u = frame.fx * in_camera.x / in_camera.z + frame.cx;
  const double v = frame.fy * in_camera.y / in_camera.z + frame.cy;
  const double margin_u = config.edge_margin * frame.width;
  const double margin_v = config.edge_margin * frame.height;
  if (u < margin_u || u > frame.width - margin_u || v < margin_v || v > frame.height - margin_v)
    return false;
  if (!frame.depth_m) return false;
  const std::optional<double> depth = frame.depth_m(static_cast<int>(u), static_cast<int>(v));
  if (!depth.has_value()) return config.unread_depth_is_clear;
  return *depth >= in_camera.z - config.occlusion_tolerance_m;
}

void StopObservations::AddFrame(const FrameGeometry& frame,
                                const std::vector<ObjectSighting>& seen,
                                const std::vector<RememberedPlace>& remembered) {
  ++frames_;
  for (const ObjectSighting& s : seen) {
    if (Distance(s.camera_pose.t, s.position) > config_.max_range_m) continue;
    sightings_.push_back(s);
    for (const RememberedPlace& r : remembered) {
      if (r.label == s.label && Across(r.position, s.position) <= config_.match_radius_m)
        matched_.insert(r.id);
    }
  }
  for (const RememberedPlace& r : remembered) {
    if (ShouldShow(config_, frame, r.position, r.seen_from)) ++expected_[r.id];
  }
}

void StopObservations::Merge(const StopObservations& other) {
  frames_ += other.frames_;
  sightings_.insert(sightings_.end(), other.sightings_.begin(), other.sightings_.end());
  for (const auto& [id, frames] : other.expected_) expected_[id] += frames;
  matched_.insert(other.matched_.begin(), other.matched_.end());
}

bool StopObservations::Settled(int64_t id) const {
  if (matched_.count(id)) return true;
  auto it = expected_.find(id);
  return it != expected_.end() && it->second >= config_.frames_to_miss;
}

std::vector<int64_t> StopObservations::Missed() const {
  std::vector<int64_t> missed;
  for (const auto& [id, frames] : expected_) {
    if (frames >= config_.frames_to_miss && !matched_.count(id)) missed.push_back(id);
  }
  return missed;
}

}  // namespace losae::orchestrator
