// What the robot has seen and where, in the store (SQLite, or PostgreSQL shared by a fleet), so it
// survives restarts: one entry per object instance (sightings of one label within a radius
// merge), and where searched-for targets were found.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_OBJECT_MEMORY_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_OBJECT_MEMORY_H_

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/geometry/se3.h"
#include "common/store/database.h"
#include "services/orchestrator/core/memory_update.h"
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
  // Stops in a row whose looks should have shown it and did not (0 once seen again).
  int misses = 0;
};

// What the memory holds of an object: present (seen at its last look), unconfirmed (missed since,
// not yet often enough to be sure), gone (missed at gone_after_misses stops in a row).
enum class ObjectState { kPresent, kUnconfirmed, kGone };
struct MemoryPolicy {
  // Two stops in a row missing a present object happen about once in a hundred with the
  // detector's miss rate of a tenth (search::TimeModel::miss_rate); a thing missed twice is gone.
  int gone_after_misses = 2;
  // Each object's history keeps its newest this many places (bounded: a farm seen every day).
  int history_per_object = 20;
};
ObjectState StateOf(const MemoryObject& object, const MemoryPolicy& policy);
const char* ObjectStateName(ObjectState state);

// What one stop's looks changed in the memory.
struct MemoryChanges {
  int refreshed = 0;  // seen where remembered
  int added = 0;      // seen where nothing of its label was remembered
  int moved = 0;      // seen elsewhere while missing from its old place: re-anchored
  int missed = 0;     // should have been seen and was not
  int gone = 0;       // of those, missed often enough now to be gone
  std::vector<int64_t> added_ids;  // the entries `added` counts
  std::vector<int64_t> missed_ids;  // the entries `missed` counts
};

// One place an object was seen at, when.
struct HistoryEntry {
  absl::Time time;
  std::string waypoint_id;
  geometry::Vec3 position;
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
  // `store_spec` as store::Open takes it: a SQLite path or a PostgreSQL URI. The schema is
  // migrated to this build's version.
  static absl::StatusOr<std::unique_ptr<ObjectMemory>> Open(const std::string& store_spec);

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
  // One stop's looks, in one transaction: each sighting refreshes the object of its label within
  // the observations' match radius, or re-anchors one of its label that is missing (a miss
  // recorded, or missed at this stop) — it was moved —, or is added; each object missed and not
  // seen gets a miss. An object missed at this stop while one of its label was added since it
  // was last seen, in a later session of looks (BeginSession), is the same thing moved: the two
  // become one, the old entry at the new place. Two first seen in one session (two of a kind
  // explored at once) become one only once the missed one is gone.
  absl::StatusOr<MemoryChanges> ApplyStop(const StopObservations& observations,
                                          const std::string& waypoint_id, absl::Time time,
                                          const MemoryPolicy& policy);
  // A session of looks begins (an exploration, an episode): what is first seen from now on was
  // seen after everything seen before.
  absl::Status BeginSession(absl::Time time);
  // When each waypoint was last swept all round by an exploration (what `Explore`'s stale_after
  // asks of); a waypoint never swept is not in the map.
  absl::Status MarkSwept(const std::string& waypoint_id, absl::Time time);
  absl::StatusOr<std::map<std::string, absl::Time>> LastSwept();
  // Where an object was seen, newest first.
  absl::StatusOr<std::vector<HistoryEntry>> History(int64_t id);
  absl::StatusOr<int> Forget(const std::vector<int64_t>& ids);
  absl::StatusOr<int> Clear();

  absl::Status RecordFound(const FoundRecord& found);
  absl::StatusOr<std::optional<FoundRecord>> LastFound(const std::string& label);

 private:
  explicit ObjectMemory(std::unique_ptr<store::Database> db);
  std::unique_ptr<store::Database> db_;
  ReadCache<std::vector<MemoryObject>> lists_;
};

// What a frame may show of the memory now, for its misses (StopObservations): every object not
// gone, where the memory holds it and from the side it was last seen.
absl::StatusOr<std::vector<RememberedPlace>> RememberedPlaces(ObjectMemory& memory,
                                                              const MemoryPolicy& policy);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_OBJECT_MEMORY_H_
