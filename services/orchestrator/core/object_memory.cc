#include "services/orchestrator/core/object_memory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <set>

#include "absl/strings/str_cat.h"

namespace losae::orchestrator {
namespace {

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS objects (
  id {ID},
  label TEXT NOT NULL, waypoint TEXT NOT NULL,
  x {REAL}, y {REAL}, z {REAL}, confidence {REAL},
  cam_x {REAL}, cam_y {REAL}, cam_z {REAL}, cam_qw {REAL}, cam_qx {REAL}, cam_qy {REAL}, cam_qz {REAL},
  first_seen {REAL}, last_seen {REAL}, sightings {INT}, misses {INT} NOT NULL DEFAULT 0);
CREATE INDEX IF NOT EXISTS objects_label ON objects(label);
CREATE TABLE IF NOT EXISTS object_history ({ROWID}
  object_id {INT} NOT NULL, time {REAL} NOT NULL, waypoint TEXT NOT NULL, x {REAL}, y {REAL}, z {REAL});
CREATE INDEX IF NOT EXISTS object_history_object ON object_history(object_id, time);
CREATE TABLE IF NOT EXISTS found (
  label TEXT NOT NULL, waypoint TEXT NOT NULL, x {REAL}, y {REAL}, z {REAL}, time {REAL});
CREATE INDEX IF NOT EXISTS found_label ON found(label, time);
CREATE TABLE IF NOT EXISTS waypoint_sweeps (waypoint TEXT PRIMARY KEY, time {REAL} NOT NULL);
CREATE TABLE IF NOT EXISTS look_sessions ({ROWID} time {REAL} NOT NULL);
CREATE INDEX IF NOT EXISTS look_sessions_time ON look_sessions(time);
)sql";

// The memory's schema, version by version. Version 1 is the schema as it stood when versions
// began; a SQLite file from before then (written by CREATE IF NOT EXISTS alone) already has its
// tables and, if older still, lacks the misses column: it gets it (every object present).
const std::vector<store::Migration>& Migrations() {
  static const auto* migrations = new std::vector<store::Migration>{
      {1, "objects, their history, finds, sweeps and look sessions", [](store::Database& db) {
         if (absl::Status made = db.Exec(db.Dialect(kSchema)); !made.ok()) return made;
         return db.AddColumnIfMissing("objects", "misses", "{INT} NOT NULL DEFAULT 0");
       }}};
  return *migrations;
}

constexpr char kColumns[] =
    "id, label, waypoint, x, y, z, confidence, cam_x, cam_y, cam_z, cam_qw, cam_qx, cam_qy, "
    "cam_qz, "
    "first_seen, last_seen, sightings, misses";

double Seconds(absl::Time t) { return absl::ToDoubleSeconds(t - absl::UnixEpoch()); }

absl::Time FromSeconds(double s) { return absl::UnixEpoch() + absl::Seconds(s); }

// Binds waypoint, x, y, z, confidence, cam_x … cam_qz (where a sighting puts an object) from
// parameter `first` on; returns the index after them.
int BindPlace(store::Statement& statement, int first, const std::string& waypoint,
              const geometry::Vec3& position, double confidence, const geometry::Se3& camera) {
  statement.Bind(first, waypoint)
      .Bind(first + 1, position.x)
      .Bind(first + 2, position.y)
      .Bind(first + 3, position.z)
      .Bind(first + 4, confidence)
      .Bind(first + 5, camera.t.x)
      .Bind(first + 6, camera.t.y)
      .Bind(first + 7, camera.t.z)
      .Bind(first + 8, camera.q.w)
      .Bind(first + 9, camera.q.x)
      .Bind(first + 10, camera.q.y)
      .Bind(first + 11, camera.q.z);
  return first + 12;
}

MemoryObject ReadObject(const store::Statement& row) {
  MemoryObject o;
  o.id = row.Int(0);
  o.label = row.Text(1);
  o.waypoint_id = row.Text(2);
  o.position = {row.Double(3), row.Double(4), row.Double(5)};
  o.confidence = row.Double(6);
  o.camera_pose = {{row.Double(7), row.Double(8), row.Double(9)},
                   {row.Double(10), row.Double(11), row.Double(12), row.Double(13)}};
  o.first_seen = FromSeconds(row.Double(14));
  o.last_seen = FromSeconds(row.Double(15));
  o.sightings = static_cast<int>(row.Int(16));
  o.misses = static_cast<int>(row.Int(17));
  return o;
}

double Distance(const geometry::Vec3& a, const geometry::Vec3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

// One more sighting of `o`, now: its place the mean of its sightings (`average`; else this one's),
// the closest view's camera and waypoint kept (the one to return to and point again), the best
// confidence, and present again.
void AddSighting(MemoryObject* o, const geometry::Vec3& at, const geometry::Se3& camera,
                 double confidence, const std::string& waypoint, absl::Time time, bool average) {
  const double n = o->sightings;
  const bool closer = Distance(camera.t, at) < Distance(o->camera_pose.t, o->position);
  o->position = average ? geometry::Vec3{(o->position.x * n + at.x) / (n + 1),
                                         (o->position.y * n + at.y) / (n + 1),
                                         (o->position.z * n + at.z) / (n + 1)}
                        : at;
  if (closer || !average) {
    o->camera_pose = camera;
    o->waypoint_id = waypoint;
  }
  o->confidence = average ? std::max(o->confidence, confidence) : confidence;
  o->last_seen = time;
  o->sightings += 1;
  o->misses = 0;
}

// Writes an object's place, sightings, misses and times back.
absl::Status UpdateObject(store::Database& db, const MemoryObject& o) {
  absl::StatusOr<store::Statement> update = db.Prepare(
      "UPDATE objects SET waypoint=?, x=?, y=?, z=?, confidence=?, cam_x=?, cam_y=?, cam_z=?, "
      "cam_qw=?, cam_qx=?, cam_qy=?, cam_qz=?, first_seen=?, last_seen=?, sightings=?, misses=? "
      "WHERE id=?");
  if (!update.ok()) return update.status();
  const int next = BindPlace(*update, 1, o.waypoint_id, o.position, o.confidence, o.camera_pose);
  update->Bind(next, Seconds(o.first_seen))
      .Bind(next + 1, Seconds(o.last_seen))
      .Bind(next + 2, static_cast<int64_t>(o.sightings))
      .Bind(next + 3, static_cast<int64_t>(o.misses))
      .Bind(next + 4, o.id);
  return update->Run();
}

// Keeps where an object was seen, its newest `keep` places only.
absl::Status AddHistory(store::Database& db, const MemoryObject& o, int keep) {
  absl::StatusOr<store::Statement> insert = db.Prepare(
      "INSERT INTO object_history (object_id, time, waypoint, x, y, z) VALUES (?, ?, ?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, o.id)
      .Bind(2, Seconds(o.last_seen))
      .Bind(3, o.waypoint_id)
      .Bind(4, o.position.x)
      .Bind(5, o.position.y)
      .Bind(6, o.position.z);
  if (absl::Status s = insert->Run(); !s.ok()) return s;
  absl::StatusOr<store::Statement> trim = db.Prepare(
      "DELETE FROM object_history WHERE object_id = ?1 AND rowid NOT IN (SELECT rowid FROM "
      "object_history WHERE object_id = ?1 ORDER BY time DESC, rowid DESC LIMIT ?2)");
  if (!trim.ok()) return trim.status();
  trim->Bind(1, o.id).Bind(2, static_cast<int64_t>(std::max(1, keep)));
  return trim->Run();
}

absl::StatusOr<int64_t> InsertObject(store::Database& db, const MemoryObject& o) {
  absl::StatusOr<store::Statement> insert = db.Prepare(
      "INSERT INTO objects (label, waypoint, x, y, z, confidence, cam_x, cam_y, cam_z, cam_qw, "
      "cam_qx, cam_qy, cam_qz, first_seen, last_seen, sightings, misses) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 0) RETURNING id");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, o.label);
  const int next = BindPlace(*insert, 2, o.waypoint_id, o.position, o.confidence, o.camera_pose);
  insert->Bind(next, Seconds(o.first_seen))
      .Bind(next + 1, Seconds(o.last_seen))
      .Bind(next + 2, static_cast<int64_t>(o.sightings));
  if (!insert->Step()) {
    if (!insert->status().ok()) return insert->status();
    return absl::InternalError("inserting an object returned no id");
  }
  const int64_t id = insert->Int(0);
  if (absl::Status s = insert->Run(); !s.ok()) return s;
  return id;
}

// Whether a session of looks (an exploration, an episode) began after `after` and by `by`.
absl::StatusOr<bool> SessionBetween(store::Database& db, absl::Time after, absl::Time by) {
  absl::StatusOr<store::Statement> select =
      db.Prepare("SELECT 1 FROM look_sessions WHERE time > ? AND time <= ? LIMIT 1");
  if (!select.ok()) return select.status();
  select->Bind(1, Seconds(after)).Bind(2, Seconds(by));
  const bool found = select->Step();
  if (!select->status().ok()) return select->status();
  return found;
}

// An object and its history; whether there was one (1) or not (0).
absl::StatusOr<int> DeleteObject(store::Database& db, int64_t id) {
  int removed = 0;
  for (const char* sql : {"DELETE FROM objects WHERE id = ?", "DELETE FROM object_history WHERE object_id = ?"}) {
    absl::StatusOr<store::Statement> remove = db.Prepare(sql);
    if (!remove.ok()) return remove.status();
    remove->Bind(1, id);
    if (absl::Status s = remove->Run(); !s.ok()) return s;
    if (removed == 0)
      removed = static_cast<int>(remove->Changes());  // the objects row, not the history's
  }
  return removed;
}

}  // namespace

absl::StatusOr<std::unique_ptr<ObjectMemory>> ObjectMemory::Open(const std::string& store_spec) {
  absl::StatusOr<std::unique_ptr<store::Database>> db = store::Open(store_spec);
  if (!db.ok()) return db.status();
  if (absl::Status migrated = (*db)->Migrate("object_memory", Migrations()); !migrated.ok()) {
    return migrated;
  }
  return std::unique_ptr<ObjectMemory>(new ObjectMemory(*std::move(db)));
}

ObjectMemory::ObjectMemory(std::unique_ptr<store::Database> db) : db_(std::move(db)) {
  if (db_->SharedWithOtherProcesses()) lists_.Disable();
}

absl::StatusOr<std::pair<MemoryObject, bool>> ObjectMemory::Record(const Sighting& s,
                                                                   double merge_radius_m) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  lists_.Invalidate();
  // Another orchestrator of the same farm may record the same object at once: the read and the
  // write are one transaction.
  return store::InTransaction(*db_, [&]() -> absl::StatusOr<std::pair<MemoryObject, bool>> {
    absl::StatusOr<store::Statement> same =
        db_->Prepare(absl::StrCat("SELECT ", kColumns, " FROM objects WHERE label = ?"));
    if (!same.ok()) return same.status();
    same->Bind(1, s.label);
    std::optional<MemoryObject> nearest;
    while (same->Step()) {
      MemoryObject o = ReadObject(*same);
      const double d = Distance(o.position, s.position);
      if (d <= merge_radius_m &&
          (!nearest.has_value() || d < Distance(nearest->position, s.position)))
        nearest = o;
    }
    if (!same->status().ok()) return same->status();
    if (nearest.has_value()) {
      MemoryObject o = *nearest;
      AddSighting(&o, s.position, s.camera_pose, s.confidence, s.waypoint_id, s.time, true);
      if (absl::Status st = UpdateObject(*db_, o); !st.ok()) return st;
      return std::make_pair(o, false);
    }
    MemoryObject o{0,      s.label, s.waypoint_id, s.position, s.confidence, s.camera_pose, s.time,
                   s.time, 1};
    absl::StatusOr<int64_t> id = InsertObject(*db_, o);
    if (!id.ok()) return id.status();
    o.id = *id;
    return std::make_pair(o, true);
  });
}

ObjectState StateOf(const MemoryObject& object, const MemoryPolicy& policy) {
  if (object.misses <= 0) return ObjectState::kPresent;
  return object.misses >= policy.gone_after_misses ? ObjectState::kGone : ObjectState::kUnconfirmed;
}

const char* ObjectStateName(ObjectState state) {
  switch (state) {
    case ObjectState::kPresent: return "present";
    case ObjectState::kUnconfirmed: return "unconfirmed";
    case ObjectState::kGone: return "gone";
  }
  return "present";
}


absl::StatusOr<MemoryChanges> ObjectMemory::ApplyStop(const StopObservations& observations,
                                                      const std::string& waypoint_id,
                                                      absl::Time time,
                                                      const MemoryPolicy& policy) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  lists_.Invalidate();
  return store::InTransaction(*db_, [&]() -> absl::StatusOr<MemoryChanges> {
    absl::StatusOr<store::Statement> all =
        db_->Prepare(absl::StrCat("SELECT ", kColumns, " FROM objects ORDER BY id"));
    if (!all.ok()) return all.status();
    std::vector<MemoryObject> objects;
    while (all->Step()) objects.push_back(ReadObject(*all));
    if (!all->status().ok()) return all->status();
    const double radius = observations.config().match_radius_m;
    const std::vector<int64_t> missed_ids = observations.Missed();
    std::set<int64_t> missed_here(missed_ids.begin(), missed_ids.end());
    std::set<int64_t> seen_here, moved_here, added_here;
    MemoryChanges out;
    for (const ObjectSighting& s : observations.sightings()) {
      MemoryObject* same = nullptr;   // of its label, within the radius: itself
      MemoryObject* missing = nullptr;  // of its label, missing: moved here
      for (MemoryObject& o : objects) {
        if (o.label != s.label) continue;
        const double d = std::hypot(o.position.x - s.position.x, o.position.y - s.position.y);
        if (d <= radius && (same == nullptr || d < std::hypot(same->position.x - s.position.x,
                                                               same->position.y - s.position.y)))
          same = &o;
        const bool is_missing = !seen_here.count(o.id) && (o.misses > 0 || missed_here.count(o.id));
        if (is_missing && (missing == nullptr || o.misses > missing->misses)) missing = &o;
      }
      if (same != nullptr) {
        // What was re-anchored or added at this stop keeps its first sighting's place.
        const geometry::Vec3 kept = same->position;
        AddSighting(same, s.position, s.camera_pose, s.confidence, waypoint_id, time, true);
        if (moved_here.count(same->id)) same->position = kept;
        if (!seen_here.count(same->id)) ++out.refreshed;
        seen_here.insert(same->id);
        missed_here.erase(same->id);
        if (absl::Status st = UpdateObject(*db_, *same); !st.ok()) return st;
        continue;
      }
      if (missing != nullptr) {
        // The same label seen elsewhere while missing from its old place: it was moved here.
        AddSighting(missing, s.position, s.camera_pose, s.confidence, waypoint_id, time, false);
        ++out.moved;
        seen_here.insert(missing->id);
        moved_here.insert(missing->id);
        missed_here.erase(missing->id);
        if (absl::Status st = UpdateObject(*db_, *missing); !st.ok()) return st;
        if (absl::Status st = AddHistory(*db_, *missing, policy.history_per_object); !st.ok())
          return st;
        continue;
      }
      MemoryObject added{0, s.label, waypoint_id, s.position, s.confidence, s.camera_pose,
                         time, time, 1};
      absl::StatusOr<int64_t> id = InsertObject(*db_, added);
      if (!id.ok()) return id.status();
      added.id = *id;
      ++out.added;
      out.added_ids.push_back(added.id);
      added_here.insert(added.id);
      seen_here.insert(added.id);
      moved_here.insert(added.id);  // its place is its first sighting's, not a mean
      if (absl::Status st = AddHistory(*db_, added, policy.history_per_object); !st.ok()) return st;
      objects.push_back(added);
    }
    for (MemoryObject& o : objects) {
      if (!missed_here.count(o.id)) continue;
      ++o.misses;
      ++out.missed;
      out.missed_ids.push_back(o.id);
      if (absl::Status st = UpdateObject(*db_, o); !st.ok()) return st;
      // Seen elsewhere since it was last seen here (and not here now): the newer entry is this
      // object, moved — at its first miss, as a sighting after the miss re-anchors it.
      MemoryObject* newer = nullptr;
      for (MemoryObject& other : objects) {
        if (other.id != o.id && other.label == o.label && other.misses == 0 &&
            other.first_seen > o.last_seen && (newer == nullptr || other.first_seen < newer->first_seen))
          newer = &other;
      }
      // Both first seen in one session (two of a kind explored at once): only once gone.
      const bool gone_now =
          StateOf(o, policy) == ObjectState::kGone && o.misses == policy.gone_after_misses;
      if (newer != nullptr && !gone_now) {
        absl::StatusOr<bool> later = SessionBetween(*db_, o.last_seen, newer->first_seen);
        if (!later.ok()) return later.status();
        if (!*later) newer = nullptr;
      }
      if (gone_now) ++out.gone;
      if (newer == nullptr) continue;
      const int64_t newer_id = newer->id;
      MemoryObject merged = *newer;
      merged.id = o.id;
      merged.first_seen = o.first_seen;
      merged.sightings = o.sightings + newer->sightings;
      if (absl::StatusOr<int> st = DeleteObject(*db_, newer_id); !st.ok()) return st.status();
      if (absl::Status st = UpdateObject(*db_, merged); !st.ok()) return st;
      if (absl::Status st = AddHistory(*db_, merged, policy.history_per_object); !st.ok())
        return st;
      o = merged;
      newer->id = -1;  // merged away
      newer->label.clear();
      ++out.moved;
      if (added_here.count(newer_id)) {
        --out.added;
        out.added_ids.erase(std::remove(out.added_ids.begin(), out.added_ids.end(), newer_id),
                            out.added_ids.end());
      }
    }
    return out;
  });
}

absl::StatusOr<std::vector<HistoryEntry>> ObjectMemory::History(int64_t id) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> select = db_->Prepare(
      "SELECT time, waypoint, x, y, z FROM object_history WHERE object_id = ? ORDER BY time DESC, "
      "rowid DESC");
  if (!select.ok()) return select.status();
  select->Bind(1, id);
  std::vector<HistoryEntry> out;
  while (select->Step()) {
    out.push_back({FromSeconds(select->Double(0)), select->Text(1),
                   {select->Double(2), select->Double(3), select->Double(4)}});
  }
  if (!select->status().ok()) return select->status();
  return out;
}

absl::StatusOr<std::vector<MemoryObject>> ObjectMemory::List(const std::string& label,
                                                             const std::string& waypoint_id) {
  return List(label, waypoint_id, 0, -1);
}

absl::StatusOr<std::vector<MemoryObject>> ObjectMemory::List(const std::string& label,
                                                             const std::string& waypoint_id,
                                                             int64_t after_id, int limit) {
  const std::string key =
      absl::StrCat(label.size(), ":", label, waypoint_id.size(), ":", waypoint_id, "|", after_id,
                   "|", limit);
  return lists_.Read(key, db_->mutex(), [&]() -> absl::StatusOr<std::vector<MemoryObject>> {
    absl::StatusOr<store::Statement> select = db_->Prepare(
        absl::StrCat("SELECT ", kColumns,
                     " FROM objects WHERE (?1 = '' OR label = ?1) AND (?2 = '' OR waypoint = ?2) "
                     "AND id > ?3 ORDER BY id LIMIT ?4"));
    if (!select.ok()) return select.status();
    select->Bind(1, label)
        .Bind(2, waypoint_id)
        .Bind(3, after_id)
        .Bind(4, limit < 0 ? std::numeric_limits<int64_t>::max() : static_cast<int64_t>(limit));
    std::vector<MemoryObject> out;
    while (select->Step()) out.push_back(ReadObject(*select));
    if (!select->status().ok()) return select->status();
    return out;
  });
}

absl::StatusOr<int> ObjectMemory::Forget(const std::vector<int64_t>& ids) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  lists_.Invalidate();
  return store::InTransaction(*db_, [&]() -> absl::StatusOr<int> {
    int removed = 0;
    for (int64_t id : ids) {
      absl::StatusOr<int> deleted = DeleteObject(*db_, id);
      if (!deleted.ok()) return deleted.status();
      removed += *deleted;
    }
    return removed;
  });
}

absl::StatusOr<int> ObjectMemory::Clear() {
  std::lock_guard<std::mutex> lock(db_->mutex());
  lists_.Invalidate();
  return store::InTransaction(*db_, [&]() -> absl::StatusOr<int> {
    absl::StatusOr<store::Statement> objects = db_->Prepare("DELETE FROM objects");
    if (!objects.ok()) return objects.status();
    if (absl::Status s = objects->Run(); !s.ok()) return s;
    if (absl::Status s = db_->Exec(
            "DELETE FROM found; DELETE FROM object_history; DELETE FROM waypoint_sweeps;");
        !s.ok())
      return s;
    return static_cast<int>(objects->Changes());
  });
}

absl::Status ObjectMemory::BeginSession(absl::Time time) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> insert =
      db_->Prepare("INSERT INTO look_sessions (time) VALUES (?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, Seconds(time));
  if (absl::Status s = insert->Run(); !s.ok()) return s;
  // The newest are what a check needs (a session after the missed one was last seen, by when
  // the newer entry was first seen): a year of daily searches fits.
  return db_->Exec(
      "DELETE FROM look_sessions WHERE rowid NOT IN (SELECT rowid FROM look_sessions ORDER BY "
      "time DESC LIMIT 2000);");
}

absl::Status ObjectMemory::MarkSwept(const std::string& waypoint_id, absl::Time time) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> upsert = db_->Prepare(
      "INSERT INTO waypoint_sweeps (waypoint, time) VALUES (?, ?) ON CONFLICT(waypoint) DO "
      "UPDATE SET time = CASE WHEN excluded.time > waypoint_sweeps.time THEN excluded.time ELSE "
      "waypoint_sweeps.time END");
  if (!upsert.ok()) return upsert.status();
  upsert->Bind(1, waypoint_id).Bind(2, Seconds(time));
  return upsert->Run();
}

absl::StatusOr<std::map<std::string, absl::Time>> ObjectMemory::LastSwept() {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> select =
      db_->Prepare("SELECT waypoint, time FROM waypoint_sweeps");
  if (!select.ok()) return select.status();
  std::map<std::string, absl::Time> out;
  while (select->Step()) out[select->Text(0)] = FromSeconds(select->Double(1));
  if (!select->status().ok()) return select->status();
  return out;
}

absl::Status ObjectMemory::RecordFound(const FoundRecord& f) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> insert =
      db_->Prepare("INSERT INTO found (label, waypoint, x, y, z, time) VALUES (?, ?, ?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, f.label)
      .Bind(2, f.waypoint_id)
      .Bind(3, f.position.x)
      .Bind(4, f.position.y)
      .Bind(5, f.position.z)
      .Bind(6, Seconds(f.time));
  return insert->Run();
}

absl::StatusOr<std::optional<FoundRecord>> ObjectMemory::LastFound(const std::string& label) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> select = db_->Prepare(
      "SELECT label, waypoint, x, y, z, time FROM found WHERE label = ? ORDER BY time DESC LIMIT "
      "1");
  if (!select.ok()) return select.status();
  select->Bind(1, label);
  std::optional<FoundRecord> out;
  if (select->Step()) {
    out = FoundRecord{select->Text(0),
                      select->Text(1),
                      {select->Double(2), select->Double(3), select->Double(4)},
                      FromSeconds(select->Double(5))};
  }
  if (!select->status().ok()) return select->status();
  return out;
}

absl::StatusOr<std::vector<RememberedPlace>> RememberedPlaces(ObjectMemory& memory,
                                                              const MemoryPolicy& policy) {
  absl::StatusOr<std::vector<MemoryObject>> objects = memory.List();
  if (!objects.ok()) return objects.status();
  std::vector<RememberedPlace> places;
  for (const MemoryObject& o : *objects) {
    if (StateOf(o, policy) == ObjectState::kGone) continue;
    places.push_back({o.id, o.label, o.position, o.camera_pose.t});
  }
  return places;
}

}  // namespace losae::orchestrator
