#include "common/search/confirmation.h"

#include <algorithm>
#include <cmath>

namespace losae::search {

absl::Status ConfirmationConfig::Validate() const {
  if (!(view_range_m > 0 && view_range_m <= 10))
    return absl::InvalidArgumentError("confirmation view range must be within (0, 10] m");
  if (!(hand_forward_m >= 0 && hand_forward_m <= 1))
    return absl::InvalidArgumentError("confirmation hand_forward_m must be within [0, 1] m");
  if (!(min_view_change_m >= 0) || !(same_place_m > 0) || !(same_height_m > 0))
    return absl::InvalidArgumentError(
        "confirmation: min_view_change_m must be >= 0 and same_place_m positive");
  if (!(same_thing_m > 0 && same_thing_m <= same_place_m))
    return absl::InvalidArgumentError("confirmation: same_thing_m must be within (0, same_place_m]");
  if (frames < 1 || frames > 8) return absl::InvalidArgumentError("confirmation frames: 1 to 8");
  if (needed < 1 || needed > frames)
    return absl::InvalidArgumentError("confirmation: needed must be within 1..frames");
  if (max_rejections_per_stop < 0)
    return absl::InvalidArgumentError("max_rejections_per_stop must be >= 0");
  if (rejections_per_place < 1)
    return absl::InvalidArgumentError("confirmation rejections_per_place must be >= 1");
  return absl::OkStatus();
}

ConfirmationView ViewFrom(const ConfirmationConfig& config, const geometry::Vec3& seen_from,
                          const geometry::Vec3& candidate) {
  const double dx = seen_from.x - candidate.x, dy = seen_from.y - candidate.y;
  const double flat = std::max(std::hypot(dx, dy), 1e-9);
  ConfirmationView view;
  view.body = {seen_from.x + config.hand_forward_m * dx / flat,
               seen_from.y + config.hand_forward_m * dy / flat, 0};
  view.hand_height_m = std::clamp(seen_from.z, 0.3, 1.6);
  return view;
}

std::optional<ConfirmationView> ConfirmationViewpoint(const ConfirmationConfig& config,
                                                      const geometry::Vec3& seen_from,
                                                      const geometry::Vec3& candidate) {
  const double dx = seen_from.x - candidate.x, dy = seen_from.y - candidate.y,
               dz = seen_from.z - candidate.z;
  const double first = std::sqrt(dx * dx + dy * dy + dz * dz);
  const double r = config.view_range_m;
  if (first < r + config.min_view_change_m || std::hypot(dx, dy) < 1e-6) return std::nullopt;
  // The camera r from the candidate on the line to the first camera.
  return ViewFrom(config,
                  {candidate.x + r * dx / first, candidate.y + r * dy / first,
                   candidate.z + r * dz / first},
                  candidate);
}

ConfirmationView SameViewAgain(const geometry::Vec3& seen_from,
                               const geometry::Vec3& first_camera_forward) {
  ConfirmationView view;
  view.walk = false;
  view.hand_height_m = std::clamp(seen_from.z, 0.3, 1.6);
  view.aim = geometry::Vec3{seen_from.x + first_camera_forward.x, seen_from.y + first_camera_forward.y,
                            seen_from.z + first_camera_forward.z};
  view.camera = seen_from;
  return view;
}

bool SamePlace(const ConfirmationConfig& config, const geometry::Vec3& candidate,
               const geometry::Vec3& again) {
  return std::hypot(candidate.x - again.x, candidate.y - again.y) <= config.same_place_m &&
         std::abs(candidate.z - again.z) <= config.same_height_m;
}

bool SameThing(const ConfirmationConfig& config, const geometry::Vec3& candidate,
               const geometry::Vec3& other) {
  return std::hypot(candidate.x - other.x, candidate.y - other.y, candidate.z - other.z) <=
         config.same_thing_m;
}

bool Rejected(const ConfirmationConfig& config, const std::vector<geometry::Vec3>& rejected,
              const geometry::Vec3& position) {
  return std::any_of(rejected.begin(), rejected.end(), [&](const geometry::Vec3& r) {
    return SamePlace(config, r, position);
  });
}

void RejectedPlaces::Reject(const ConfirmationConfig& config, const geometry::Vec3& at,
                            int visit) {
  for (Place& place : places_) {
    if (!SamePlace(config, place.at, at)) continue;
    place.last_visit = visit;
    ++place.times;
    return;
  }
  places_.push_back({at, visit, 1});
}

std::vector<geometry::Vec3> RejectedPlaces::NotCheckedAt(const ConfirmationConfig& config,
                                                         int visit) const {
  std::vector<geometry::Vec3> out;
  for (const Place& place : places_) {
    if (place.last_visit == visit || place.times >= config.rejections_per_place)
      out.push_back(place.at);
  }
  return out;
}

}  // namespace losae::search
