// The search's own estimate of the seconds an episode has left, for the tablet's "about 2 minutes
// left": the stops ahead under the time model the default search (expected_time) plans with.
// Pure.
#ifndef LOSAE_COMMON_SEARCH_TIME_LEFT_H_
#define LOSAE_COMMON_SEARCH_TIME_LEFT_H_

#include <optional>
#include <vector>

#include "absl/status/status.h"

namespace losae::search {

// The one time model of the planner, the search policy and the ETA: a stop costs its walk at
// walk_speed_mps plus its scan (scan_seconds_per_stop + scan_seconds_per_object per remembered
// object there; side views and a look round are priced in the same units, look_plan.h); a find
// costs find_seconds (walking up to the target and grasping it) before the walk home; the detector
// misses a present target with miss_rate. These defaults are where a robot starts: each robot's
// own figures are learned from what it does (time_learning.h). The default scan prices an object
// at 6 s, about a third of what its looks take (eight hand-camera views at about 2 s each;
// measured in the simulator, a stop's first visit took 8.3 views per remembered object, 117
// stops on four farms): priced at the 16 s they take, the planner walks past stops it now scans
// on the way and the side-view rule, its side views dearer, takes fewer; on the bench that lost
// SPL (campus 0.75 → 0.68) and first-pass detection (yards_1 1.00 → 0.94), though it found
// sooner on most unseen farms (docs/evaluation.md, 2026-12-25). A robot that learns its times
// comes to that price; what the side-view rule reckons hidden is what to mend first.
struct TimeModel {
  double walk_speed_mps = 1.0;
  double scan_seconds_per_stop = 4.0;
  double scan_seconds_per_object = 6.0;
  double find_seconds = 20.0;
  double miss_rate = 0.1;

  absl::Status Validate() const;
};

// One stop ahead, in the order it will be visited.
struct LegAhead {
  double walk_m = 0;       // from the previous stop (for the first: from where the robot is)
  int objects = 0;         // remembered objects looked at there
  double probability = 0;  // that the target is there, given it has not been found yet
  double home_m = 0;       // from the stop back to the episode's start
  // The looks' seconds when they are not a plain scan of `objects` (side views, a look around).
  std::optional<double> look_s;
};

// Expected seconds until the episode ends: each stop holds the target with its probability and
// shows it with 1 − miss_rate; a find ends the search at the end of that stop's scan, takes
// find_seconds and walks home (when `return_home`); otherwise the search ends after the last stop ahead (the give-up
// rule), where the robot stays. The probabilities need not sum to 1: the rest lies beyond where the
// search gives up.
double ExpectedSecondsLeft(const TimeModel& model, const std::vector<LegAhead>& ahead,
                           bool return_home);

// The same outcomes as a distribution: the episode ends at each leg with the chance of a find
// there (and then walks home), or after the last leg unfound. A worker reads the median ("about 2
// minutes") and the 90th percentile ("at most 6"); the mean is ExpectedSecondsLeft.
struct SecondsLeft {
  double mean = 0;
  double median = 0;
  double p90 = 0;
  // The mean distance of the outcomes from the median: how far off a worker should expect "about
  // 2 minutes" to be, by the belief itself. No estimate from this belief errs less on average; a
  // belief right about its own uncertainty errs about this much.
  double expected_error = 0;
};
SecondsLeft SecondsLeftDistribution(const TimeModel& model, const std::vector<LegAhead>& ahead,
                                    bool return_home);

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_TIME_LEFT_H_
