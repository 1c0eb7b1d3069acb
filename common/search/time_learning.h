// Learning a robot's time model from what it does: each walk's map distance and seconds (from the
// navigation's start to its end), each searched stop's looks and seconds, each find's walk-up and
// grasp. Kept as sums (a few numbers that persist per robot and merge across episodes); the model
// is the defaults updated by them, each default weighing as `prior_weight` observations (one: a
// robot far from the defaults, a simulator at ten times real speed, is priced by its own pace
// within a few episodes), so a new robot starts from the documented defaults and a robot with a
// history is priced by its own. Pure.
#ifndef LOSAE_COMMON_SEARCH_TIME_LEARNING_H_
#define LOSAE_COMMON_SEARCH_TIME_LEARNING_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/search/search_policy.h"
#include "common/search/time_left.h"

namespace losae::search {

struct TimeObservations {
  // Walks: metres along the map's edges (what the ETA prices) and the seconds they took.
  int walks = 0;
  double walk_m = 0;
  double walk_s = 0;
  // Scans, as least-squares sums of look seconds = scan_seconds_per_stop · stops +
  // scan_seconds_per_object · object_looks (the visit's LookWork, its walks between viewpoints
  // taken out).
  int scans = 0;
  double stops_stops = 0, stops_looks = 0, looks_looks = 0, stops_y = 0, looks_y = 0;
  // Finds: from the find to the start of the walk home (walk up, grasp).
  int finds = 0;
  double find_s = 0;

  // Walks under 1 m say more about the robot's start-up than its speed: left out.
  void AddWalk(double map_m, double seconds);
  // `seconds` from the start of the stop's looks to their end; `walk_speed_mps` prices the walks
  // between viewpoints within them.
  void AddScan(const LookWork& work, double seconds, double walk_speed_mps);
  void AddFind(double seconds);
  // Adds `other`; past `kMaxRemembered` observations of a kind the old ones are scaled down, so a
  // robot whose pace changed (terrain, a firmware update) is priced by its recent work.
  void Merge(const TimeObservations& other);
  static constexpr int kMaxRemembered = 400;

  // "walks=3 walk_m=…": what the orchestrator's store keeps per robot.
  std::string Encode() const;
  static absl::StatusOr<TimeObservations> Decode(absl::string_view text);
};

// The defaults updated by what was seen (miss_rate is the detector's, not learned here).
TimeModel LearnedTimeModel(const TimeModel& defaults, const TimeObservations& seen,
                           double prior_weight = 1.0);

// What the time model does not capture (the computer's share of a simulated episode, a belief
// surer than the world warrants), learned from how the first ETA of finished episodes compared
// with what they then took, as split-conformal factors of the model's median: the median times
// the median of actual / median, the p90 the median times the ⌈0.9·(n+1)⌉-th smallest actual /
// median (so that, episodes being alike, the actual falls below it nine times in ten). Anchored
// on the median, not the model's own p90: the p90 moves with the search's tail as the farm's is
// learned (calibration.h, SearchTail), so factors of it fitted on a farm's first episodes do not
// carry over to the later ones (the bench farms' coverage, 75-100 % either way, README).
struct EtaRecord {
  double median_s = 0;  // the first estimate, before any correction
  double p90_s = 0;  // kept for the record; the fit does not use it
  double actual_s = 0;  // from that estimate to the episode's end, by the clock
};
struct EtaCorrection {
  double median_factor = 1.0;
  double p90_factor = 1.0;
  int episodes = 0;  // 0: too few records, no correction
};
// Records with non-positive or non-finite figures are left out; below `min_episodes`, none.
EtaCorrection FitEtaCorrection(const std::vector<EtaRecord>& records, int min_episodes = 5);

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_TIME_LEARNING_H_
