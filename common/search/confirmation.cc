#include "common/search/confirmation.h"

#include <algorithm>
#include <cmath>

namespace losae::search {

absl::Status ConfirmationConfig::Validate() const {
  if (!(view_distance_m > 0 && view_distance_m <= 10))
    return absl::InvalidArgumentError("confirmation view distance must be within (0, 10] m");
  if (!(min_view_change_m >= 0) || !(same_place_m > 0))
    return absl::InvalidArgumentError(
        "confirmation: min_view_change_m must be >= 0 and same_place_m positive");
  if (frames < 1 || frames > 8) return absl::InvalidArgumentError("confirmation frames: 1 to 8");
  if (needed < 1 || needed > frames)
    return absl::InvalidArgumentError("confirmation: needed must be within 1..frames");
  if (!(hand_height_m >= 0.2 && hand_height_m <= 1.8))
    return absl::InvalidArgumentError("confirmation hand height must be within 0.2..1.8 m");
  if (max_rejections_per_stop < 0)
    return absl::InvalidArgumentError("max_rejections_per_stop must be >= 0");
  return absl::OkStatus();
}

std::optional<geometry::Vec3> ConfirmationViewpoint(const ConfirmationConfig& config,
                                                    const geometry::Vec3& seen_from,
                                                    const geometry::Vec3& candidate) {
  const double dx = seen_from.x - candidate.x, dy = seen_from.y - candidate.y;
  const double first = std::hypot(dx, dy);
  const double d = config.view_distance_m;
  if (first < d + config.min_view_change_m) return std::nullopt;
  return geometry::Vec3{candidate.x + d * dx / first, candidate.y + d * dy / first, 0};
}

bool SamePlace(const ConfirmationConfig& config, const geometry::Vec3& candidate,
               const geometry::Vec3& again) {
  return std::hypot(candidate.x - again.x, candidate.y - again.y) <= config.same_place_m;
}

bool Rejected(const ConfirmationConfig& config, const std::vector<geometry::Vec3>& rejected,
              const geometry::Vec3& position) {
  return std::any_of(rejected.begin(), rejected.end(), [&](const geometry::Vec3& r) {
    return SamePlace(config, r, position);
  });
}

}  // namespace losae::search
