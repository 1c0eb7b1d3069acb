// What a stop's frames say about the memory: each object a frame shows is a sighting, and each
// remembered object a frame should have shown and did not is a miss. A remembered object should
// have been in a frame when its place lies inside the picture (away from its edges), between the
// camera's near limit and the range a thing is read reliably, and the frame's depth at that pixel
// reaches it or reads nothing there (nothing stands in front of it). A stop gives each object at
// most one miss, and none when any of its frames showed it. Pure: no gRPC, no database.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_MEMORY_UPDATE_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_MEMORY_UPDATE_H_

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <cmath>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "common/geometry/se3.h"

namespace losae::orchestrator {

struct VisibilityConfig {
  // Nearer than this the hand camera does not hold a thing whole.
  double min_range_m = 0.3;
  // Farther, a thing is too small in the frame to be read reliably (and the detector's look-alike
  // misreads grow with distance): neither a sighting nor a miss.
  double max_range_m = 3.0;
  // The share of the picture's width and height at each edge where a thing is not read whole.
  double edge_margin = 0.1;
  // The depth at the object's pixel may be this much short of it (the object's own front, depth
  // noise) and it still counts as in view; shorter, something stands in front of it.
  double occlusion_tolerance_m = 0.35;
  // Whether a depth image's pixel with no reading counts as nothing in front of the object: a
  // depth camera reads nothing where nothing is within its range (the sky, the ground far off;
  // the simulator's 10 m). Without this a thing on a shelf or a table, seen level or from a
  // little above, could never be missed: the ray through it meets nothing behind it (measured in
  // the simulator under churn, four generate_farms --clutter wide farms, seed 7105: after a
  // whole-farm refresh every night, four of the six wrong entries of one farm's memory were
  // objects 1.5 m up that had been carried off days before, never missed). False for a camera
  // whose readings drop out where something does stand (sunlight on a time-of-flight sensor):
  // then no reading says nothing.
  bool unread_depth_is_clear = true;
  // A sighting within this of a remembered object of its label is that object.
  double match_radius_m = 0.5;
  // For a detector that reads a thing from one side only (a marker on one face), a remembered
  // object should show only to a camera within this angle (radians, about the vertical) of the
  // side it was seen from. π, the default: from every side, as the simulator's markers (on every
  // face and the top) and a detector of shapes read them. The side kept is that of the closest
  // view, often a side view a metre off the waypoint's line: at 1.05 (60°) four of 28 objects on
  // a development farm under churn could never be missed from their own waypoint again (104° and
  // 145° off it), and stayed in the memory through every sweep after they had gone.
  double max_view_angle = M_PI;
  // A stop misses an object only when at least this many of its frames should have shown it: one
  // frame with it near an edge is weak evidence.
  int frames_to_miss = 2;

  absl::Status Validate() const;
};

// One frame's geometry: the camera's pose in the map (x right, y down, z forward), its pinhole
// intrinsics, and its depth (metres at a pixel; nullopt where there is no reading).
struct FrameGeometry {
  geometry::Se3 map_T_camera;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  std::function<std::optional<double>(int u, int v)> depth_m;
};

struct RememberedPlace {
  int64_t id = 0;
  std::string label;
  geometry::Vec3 position;
  // Where the camera was when it was seen (its closest view); unset: from anywhere.
  std::optional<geometry::Vec3> seen_from;
};

struct ObjectSighting {
  std::string label;
  geometry::Vec3 position;
  double confidence = 0;
  geometry::Se3 camera_pose;
};

// Whether `place` should show in the frame (the rules above; seen before from `seen_from`, only
// to a camera on about that side of it).
bool ShouldShow(const VisibilityConfig& config, const FrameGeometry& frame,
                const geometry::Vec3& place,
                const std::optional<geometry::Vec3>& seen_from = std::nullopt);

// The frames of one stop, added as perception reads them.
class StopObservations {
 public:
  explicit StopObservations(VisibilityConfig config = {}) : config_(std::move(config)) {}

  // A frame, what it showed (positioned detections of every label) and the remembered objects it
  // may have shown.
  void AddFrame(const FrameGeometry& frame, const std::vector<ObjectSighting>& seen,
                const std::vector<RememberedPlace>& remembered);

  // Another scan's frames of the same stop (a scan looked at again after a rejected candidate).
  void Merge(const StopObservations& other);

  // Every sighting within range, in the order seen.
  const std::vector<ObjectSighting>& sightings() const { return sightings_; }
  // The remembered objects some frame should have shown and none did.
  std::vector<int64_t> Missed() const;
  // The remembered objects a frame showed.
  const std::set<int64_t>& matched() const { return matched_; }
  // Whether the frames settled `id` either way: a frame showed it, or enough should have to miss it.
  bool Settled(int64_t id) const;
  int frames() const { return frames_; }
  const VisibilityConfig& config() const { return config_; }

 private:
  VisibilityConfig config_;
  std::vector<ObjectSighting> sightings_;
  std::map<int64_t, int> expected_;  // frames that should have shown each
  std::set<int64_t> matched_;
  int frames_ = 0;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_MEMORY_UPDATE_H_
