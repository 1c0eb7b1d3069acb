// Exploration: every waypoint of the map in the order the planner finds shortest, and at each a
// camera sweep all around (the paper sweeps 120° ahead; the robot turns to cover the rest), every
// detection located in the map frame and registered in the object memory.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EXPLORER_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EXPLORER_H_

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/clients.h"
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
  double min_confidence = 0.8;
  // Sightings of one label closer than this are one object.
  double merge_radius_m = 0.4;

  absl::Status Validate() const;
};

using ExploreProgress = std::function<void(const v1::ExploreEvent&)>;

// `waypoints` empty = all. Returns when done, on the first error, or when `cancelled` turns true
// (what was registered by then stays).
absl::Status Explore(RobotSession& robot, PlanningClient& planning, PerceptionClient& perception,
                     ObjectMemory& memory, const std::vector<std::string>& waypoints,
                     const ExploreConfig& config, const ExploreProgress& progress,
                     const std::atomic<bool>& cancelled);

// MemoryObject → the API's SeenObject.
v1::SeenObject ToSeenObject(const MemoryObject& object, const MemoryPolicy& policy = {});

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EXPLORER_H_
