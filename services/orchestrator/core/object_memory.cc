#include "services/orchestrator/core/object_memory.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "absl/strings/str_cat.h"

namespace losae::orchestrator {
namespace {

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS objects (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  label TEXT NOT NULL, waypoint TEXT NOT NULL,
  x REAL, y REAL, z REAL, confidence REAL,
  cam_x REAL, cam_y REAL, cam_z REAL, cam_qw REAL, cam_qx REAL, cam_qy REAL, cam_qz REAL,
  first_seen REAL, last_seen REAL, sightings INTEGER);
CREATE INDEX IF NOT EXISTS objects_label ON objects(label);
CREATE TABLE IF NOT EXISTS found (
  label TEXT NOT NULL, waypoint TEXT NOT NULL, x REAL, y REAL, z REAL, time REAL);
CREATE INDEX IF NOT EXISTS found_label ON found(label, time);
)sql";

constexpr char kColumns[] =
    "id, label, waypoint, x, y, z, confidence, cam_x, cam_y, cam_z, cam_qw, cam_qx, cam_qy, "
    "cam_qz, "
    "first_seen, last_seen, sightings";

double Seconds(absl::Time t) { return absl::ToDoubleSeconds(t - absl::UnixEpoch()); }

absl::Time FromSeconds(double s) { return absl::UnixEpoch() + absl::Seconds(s); }

// Binds waypoint, x, y, z, confidence, cam_x … cam_qz (where a sighting puts an object) from
// parameter `first` on; returns the index after them.
int BindPlace(sqlite::Statement& statement, int first, const std::string& waypoint,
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

MemoryObject ReadObject(const sqlite::Statement& row) {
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
  return o;
}

double Distance(const geometry::Vec3& a, const geometry::Vec3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

}  // namespace

absl::StatusOr<std::unique_ptr<ObjectMemory>> ObjectMemory::Open(const std::string& path) {
  absl::StatusOr<std::unique_ptr<sqlite::Database>> db = sqlite::Database::Open(path, kSchema);
  if (!db.ok()) return db.status();
  return std::unique_ptr<ObjectMemory>(new ObjectMemory(*std::move(db)));
}

absl::StatusOr<std::pair<MemoryObject, bool>> ObjectMemory::Record(const Sighting& s,
                                                                   double merge_radius_m) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  lists_.Invalidate();
  absl::StatusOr<sqlite::Statement> same =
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
  const double t = Seconds(s.time);
  if (nearest.has_value()) {
    MemoryObject o = *nearest;
    const double n = o.sightings;
    o.position = {(o.position.x * n + s.position.x) / (n + 1),
                  (o.position.y * n + s.position.y) / (n + 1),
                  (o.position.z * n + s.position.z) / (n + 1)};
    // The closest view is the one to return to: its waypoint is where the object is, and its camera
    // pose the one to point again.
    auto view_distance = [](const geometry::Se3& camera, const geometry::Vec3& p) {
      return Distance(camera.t, p);
    };
    if (view_distance(s.camera_pose, s.position) < view_distance(o.camera_pose, o.position)) {
      o.camera_pose = s.camera_pose;
      o.waypoint_id = s.waypoint_id;
    }
    o.confidence = std::max(o.confidence, s.confidence);
    o.last_seen = s.time;
    o.sightings += 1;
    absl::StatusOr<sqlite::Statement> update = db_->Prepare(
        "UPDATE objects SET waypoint=?, x=?, y=?, z=?, confidence=?, cam_x=?, cam_y=?, cam_z=?, "
        "cam_qw=?, cam_qx=?, cam_qy=?, cam_qz=?, last_seen=?, sightings=? WHERE id=?");
    if (!update.ok()) return update.status();
    const int next = BindPlace(*update, 1, o.waypoint_id, o.position, o.confidence, o.camera_pose);
    update->Bind(next, t).Bind(next + 1, static_cast<int64_t>(o.sightings)).Bind(next + 2, o.id);
    if (absl::Status st = update->Run(); !st.ok()) return st;
    return std::make_pair(o, false);
  }
  absl::StatusOr<sqlite::Statement> insert = db_->Prepare(
      "INSERT INTO objects (label, waypoint, x, y, z, confidence, cam_x, cam_y, cam_z, cam_qw, "
      "cam_qx, cam_qy, cam_qz, first_seen, last_seen, sightings) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 1)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, s.label);
  const int next = BindPlace(*insert, 2, s.waypoint_id, s.position, s.confidence, s.camera_pose);
  insert->Bind(next, t).Bind(next + 1, t);
  if (absl::Status st = insert->Run(); !st.ok()) return st;
  MemoryObject o{db_->LastInsertId(), s.label, s.waypoint_id, s.position, s.confidence,
                 s.camera_pose,       s.time,  s.time,        1};
  return std::make_pair(o, true);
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
    absl::StatusOr<sqlite::Statement> select = db_->Prepare(
        absl::StrCat("SELECT ", kColumns,
                     " FROM objects WHERE (?1 = '' OR label = ?1) AND (?2 = '' OR waypoint = ?2) "
                     "AND id > ?3 ORDER BY id LIMIT ?4"));
    if (!select.ok()) return select.status();
    select->Bind(1, label)
        .Bind(2, waypoint_id)
        .Bind(3, after_id)
        .Bind(4, static_cast<int64_t>(limit));
    std::vector<MemoryObject> out;
    while (select->Step()) out.push_back(ReadObject(*select));
    if (!select->status().ok()) return select->status();
    return out;
  });
}

absl::StatusOr<int> ObjectMemory::Forget(const std::vector<int64_t>& ids) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  lists_.Invalidate();
  int removed = 0;
  for (int64_t id : ids) {
    absl::StatusOr<sqlite::Statement> remove = db_->Prepare("DELETE FROM objects WHERE id = ?");
    if (!remove.ok()) return remove.status();
    remove->Bind(1, id);
    if (absl::Status s = remove->Run(); !s.ok()) return s;
    removed += db_->Changes();
  }
  return removed;
}

absl::StatusOr<int> ObjectMemory::Clear() {
  std::lock_guard<std::mutex> lock(db_->mutex());
  lists_.Invalidate();
  if (absl::Status s = db_->Exec("DELETE FROM objects;"); !s.ok()) return s;
  const int removed = db_->Changes();
  if (absl::Status s = db_->Exec("DELETE FROM found;"); !s.ok()) return s;
  return removed;
}

absl::Status ObjectMemory::RecordFound(const FoundRecord& f) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<sqlite::Statement> insert =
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
  absl::StatusOr<sqlite::Statement> select = db_->Prepare(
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

}  // namespace losae::orchestrator
