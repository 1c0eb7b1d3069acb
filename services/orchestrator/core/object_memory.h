// What the robot has seen and where, in SQLite (WAL), so it survives restarts: one entry per object
// instance (sightings of one label within a radius merge), and where searched-for targets were
// found.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_OBJECT_MEMORY_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_OBJECT_MEMORY_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/geometry/se3.h"
#include "common/sqlite/database.h"
#include "services/orchestrator/core/read_cache.h"

namespace losae::orchestrator {

struct MemoryObject {
  int64_t id = 0;
  std::string label;
  std::string waypoint_id;    // where the closest view was taken
  geometry::Vec3 position;    // map frame, the mean of the sightings
  double confidence = 0;      // the best sighting's
  geometry::Se3 camera_pose;  // map_T_camera of the closest view
  absl::Time first_seen;
  absl::Time last_seen;
  int sightings = 0;
};

struct Sighting {
  std::string label;
  std::string waypoint_id;
  geometry::Vec3 position;
  double confidence = 0;
  geometry::Se3 camera_pose;
  absl::Time time;
};

struct FoundRecord {
  std::string label;
  std::string waypoint_id;
  geometry::Vec3 position;
  absl::Time time;
};

class ObjectMemory {
 public:
  static absl::StatusOr<std::unique_ptr<ObjectMemory>> Open(const std::string& path);

  // Merges into the entry of the same label within `merge_radius_m` (the position becomes the mean
  // of its sightings), else adds an entry. Returns the entry and whether it is new.
  absl::StatusOr<std::pair<MemoryObject, bool>> Record(const Sighting& sighting,
                                                       double merge_radius_m);
  // Filters are exact matches; empty = any.
  absl::StatusOr<std::vector<MemoryObject>> List(const std::string& label = "",
                                                 const std::string& waypoint_id = "");
  // A page in id order: at most `limit` (negative = all) with ids above `after_id`.
  absl::StatusOr<std::vector<MemoryObject>> List(const std::string& label,
                                                 const std::string& waypoint_id, int64_t after_id,
                                                 int limit);
  absl::StatusOr<int> Forget(const std::vector<int64_t>& ids);
  absl::StatusOr<int> Clear();

  absl::Status RecordFound(const FoundRecord& found);
  absl::StatusOr<std::optional<FoundRecord>> LastFound(const std::string& label);

 private:
  explicit ObjectMemory(std::unique_ptr<sqlite::Database> db) : db_(std::move(db)) {}
  std::unique_ptr<sqlite::Database> db_;
  ReadCache<std::vector<MemoryObject>> lists_;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_OBJECT_MEMORY_H_
