// Confirming a find before the search believes it (issue 29): a detector can be wrong — a
// look-alike, a misread marker, clutter taken for the target — and a robot that walks home on a
// false find has failed the worker worse than one that searched on. One detection is a candidate;
// it becomes the find only when a second look, from a viewpoint the first was not, sees the
// target again where the first saw it. Pure geometry and rules; the orchestrator walks and looks.
#ifndef LOSAE_COMMON_SEARCH_CONFIRMATION_H_
#define LOSAE_COMMON_SEARCH_CONFIRMATION_H_

#include <vector>

#include "absl/status/status.h"
#include "common/geometry/se3.h"

namespace losae::search {

struct ConfirmationConfig {
  // Off: the first detection is the find (the paper's rule; an ablation).
  bool enabled = true;
  // The second look is taken this far (camera to candidate, along the ground) from the candidate:
  // close enough that a marker reads large, far enough that the whole object is in view.
  double view_distance_m = 1.4;
  // The second viewpoint must differ from the first by at least this much; a candidate first seen
  // from that close already is looked at again from a step to its side.
  double min_view_change_m = 0.5;
  // A later detection confirms the candidate when it lies within this of it (markers on one object
  // read a few centimetres apart; two objects on a farm stand farther apart than this).
  double same_place_m = 0.5;
  // Frames at the second viewpoint (each read anew); any one that shows the target confirms.
  int frames = 2;
  // Candidates rejected at one stop before its scan gives up on candidates there.
  int max_rejections_per_stop = 2;

  absl::Status Validate() const;
};

// Where the robot's body goes for the second look at `candidate`, first seen from a camera at
// `seen_from` (map frame, z ignored): on the line from the candidate back towards the first
// viewpoint, `view_distance_m` from it; when that is within `min_view_change_m` of the first
// viewpoint, at the same distance a quarter turn round the candidate instead.
geometry::Vec3 ConfirmationViewpoint(const ConfirmationConfig& config,
                                     const geometry::Vec3& seen_from,
                                     const geometry::Vec3& candidate);

// Whether `again` (a detection of the target's label on the second look) is the candidate.
bool SamePlace(const ConfirmationConfig& config, const geometry::Vec3& candidate,
               const geometry::Vec3& again);

// Whether `position` is one of the `rejected` candidates (a detection there is the same misread).
bool Rejected(const ConfirmationConfig& config, const std::vector<geometry::Vec3>& rejected,
              const geometry::Vec3& position);

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_CONFIRMATION_H_
