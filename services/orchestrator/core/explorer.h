// Exploration: every waypoint of the map (or those asked for, or those of them not swept for a
// while) in the order the planner finds shortest, and at each a camera sweep all around (the
// paper sweeps 120° ahead; the robot turns to cover the rest), every detection located in the map
// frame and registered in the object memory.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EXPLORER_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EXPLORER_H_

#include <atomic>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/memory_update.h"
#include "services/orchestrator/core/object_memory.h"
#include "services/orchestrator/core/robot_session.h"

namespace losae::orchestrator {

struct ExploreConfig {
  double sweep_degrees = 120;
  int sweep_steps = 4;
  // Body headings per waypoint, evenly spaced: 3 × 120° covers the full circle.
  int headings = 3;
  // Camera pitches (radians, down positive): the ground near the robot, bench height, high shelves.
  std::vector<double> pitches = {0.6, 0.05, -0.45};
  // Then, with the hand raised to the search's scan height (RobotSessionConfig::scan_hand_in_body),
  // rings of views at even headings, each aimed this far out at this height, as a search's look
  // round (search::PlanLookAround's rings: the ground near, a table's height and a shelf 2 m
  // out). From the sweep's hand, 0.7 m up, what stands within a metre is too near: a thing on the
  // ground there is below the bottom of the view ahead and wider than the views' overlap beside,
  // and a shelf 1.2-1.5 m up is above every view, pitched up at it the camera sees a box's bottom
  // and a side too slanted to read (measured in the simulator: the exploration missed 3 of 91
  // objects of four generate_farms --clutter wide farms, seed 7105, and 5 of 190 on eight others,
  // every one 1.2-1.5 m up within 1 m of its waypoint, and a toolbox on the ground 0.79 m from its
  // waypoint; a box placed 0.6-0.8 m from a waypoint was missed at 5 of 24 bearings). From the
  // raised hand a shelf 1.2 m up within a metre is below the shelf ring's view and above the near
  // ring's, and the table ring holds it (with the other two only, 2 of those 91 were missed).
  // The table and shelf rings take 8 views, not 6: the hand stands 0.2 m ahead of the body, so a
  // shelf's box 0.6-0.75 m from the waypoint can be 0.4-0.55 m from the camera, 35-45° wide,
  // and six 60° views hold it whole only near their middles (a probe, one box at 24 bearings by
  // each of 360 waypoints at 0-1.5 m up and 0.6-0.9 m out: 6/6/6 missed 21, every one 1.2-1.5 m
  // up; 6/8/8 missed 4; 6/10/10 missed 3; a shelf ring aimed at 1.9 m, 5). 22 views, 0.6 times
  // the sweep's 36. Empty: none.
  struct RaisedRing {
    int views = 6;
    double distance_m = 1.0;
    double height_m = 0.2;
  };
  std::vector<RaisedRing> raised_rings = {{6, 1.0, 0.2}, {8, 2.0, 0.9}, {8, 2.0, 1.7}};
  double min_confidence = 0.8;
  // Sightings of one label closer than this are one object.
  double merge_radius_m = 0.4;
  // Each waypoint's frames update the memory as a search stop's do (ObjectMemory::ApplyStop):
  // what a sweep should have shown and did not gets a miss, what was seen elsewhere is moved.
  // Off: every sighting is recorded (Record), nothing is ever missed.
  bool update_memory = false;
  // With update_memory: a remembered object this near the waypoint that the sweep neither showed
  // nor should have shown in enough frames to miss it is looked at, aimed at, at each of these
  // yaw offsets, as a search's scan looks at what it remembers. The hand camera's sweep holds the
  // ground from about 1.3 m out: on a development farm under churn, things 1-2 m from their
  // waypoint that had been taken away stayed in the memory through twelve nightly sweeps.
  double check_radius_m = 3.0;
  std::vector<double> check_yaw_offsets = {-0.15, 0.15};
  VisibilityConfig visibility;
  MemoryPolicy memory_policy;

  absl::Status Validate() const;
};

// "VIEWS/DISTANCE/HEIGHT,..." (e.g. "6/1.0/0.2,8/2.0/0.9"), each ring as ExploreConfig::RaisedRing;
// "" or "none": no rings. The error names the ring that does not parse.
absl::StatusOr<std::vector<ExploreConfig::RaisedRing>> ParseRaisedRings(absl::string_view text);
std::string RaisedRingsText(const std::vector<ExploreConfig::RaisedRing>& rings);

// Which waypoints an exploration sweeps: those named (empty: the whole map), and of them, with
// `stale_after`, only those no exploration swept within that long.
struct ExploreScope {
  std::vector<std::string> waypoints;
  std::optional<absl::Duration> stale_after;
};

// `waypoints` split by when each was last swept (ObjectMemory::LastSwept): those swept longer than
// `stale_after` before `now`, or never, and the rest; each in the order given.
struct StaleSplit {
  std::vector<std::string> stale, fresh;
};
StaleSplit SplitStale(const std::vector<std::string>& waypoints,
                      const std::map<std::string, absl::Time>& last_swept, absl::Time now,
                      absl::Duration stale_after);

using ExploreProgress = std::function<void(const v1::ExploreEvent&)>;

// Returns when done, on the first error, or when `cancelled` turns true (what was registered by
// then stays). Each waypoint swept whole is marked swept (ObjectMemory::MarkSwept).
absl::Status Explore(RobotSession& robot, PlanningClient& planning, PerceptionClient& perception,
                     ObjectMemory& memory, const ExploreScope& scope, const ExploreConfig& config,
                     const ExploreProgress& progress, const std::atomic<bool>& cancelled);

// MemoryObject → the API's SeenObject.
v1::SeenObject ToSeenObject(const MemoryObject& object, const MemoryPolicy& policy = {});

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EXPLORER_H_
