#include "services/orchestrator/core/learned_store.h"

#include <algorithm>
#include <mutex>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"

namespace losae::orchestrator {
namespace {

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS robot_times (robot TEXT PRIMARY KEY, observations TEXT NOT NULL, updated {REAL});
CREATE TABLE IF NOT EXISTS calibration_samples (
  episode_id TEXT PRIMARY KEY, added {REAL} NOT NULL, belief TEXT NOT NULL, true_waypoint TEXT NOT NULL,
  vain_searches {INT} NOT NULL DEFAULT 0);
CREATE INDEX IF NOT EXISTS calibration_samples_added ON calibration_samples(added);
CREATE TABLE IF NOT EXISTS eta_records (
  id {ID}, robot TEXT NOT NULL, median {REAL} NOT NULL, p90 {REAL} NOT NULL, actual {REAL} NOT NULL);
CREATE INDEX IF NOT EXISTS eta_records_robot ON eta_records(robot, id);
)sql";

// Version 1 is the schema as it stood when versions began (a SQLite file from before samples
// counted the searches in vain gets the column, none each).
const std::vector<store::Migration>& Migrations() {
  static const auto* migrations = new std::vector<store::Migration>{
      {1, "robot times, calibration samples, ETA records", [](store::Database& db) {
         if (absl::Status made = db.Exec(db.Dialect(kSchema)); !made.ok()) return made;
         return db.AddColumnIfMissing("calibration_samples", "vain_searches",
                                      "{INT} NOT NULL DEFAULT 0");
       }}};
  return *migrations;
}

// One candidate a line: "probability<TAB>waypoint" (a waypoint id has no tab or newline; one
// that had would be left out).
std::string EncodeBelief(const std::vector<search::Candidate>& belief) {
  std::string out;
  for (const search::Candidate& c : belief) {
    if (c.waypoint_id.find_first_of("\t\n") != std::string::npos) continue;
    absl::StrAppend(&out, absl::StrFormat("%.17g", c.probability), "\t", c.waypoint_id, "\n");
  }
  return out;
}

std::vector<search::Candidate> DecodeBelief(const std::string& text) {
  std::vector<search::Candidate> belief;
  for (absl::string_view line : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    std::pair<absl::string_view, absl::string_view> parts =
        absl::StrSplit(line, absl::MaxSplits('\t', 1));
    double p = 0;
    if (!absl::SimpleAtod(parts.first, &p)) continue;
    belief.push_back({"", std::string(parts.second), p});
  }
  return belief;
}

double NowSeconds() { return absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch()); }

}  // namespace

absl::StatusOr<std::unique_ptr<LearnedStore>> LearnedStore::Open(const std::string& store_spec) {
  absl::StatusOr<std::unique_ptr<store::Database>> db = store::Open(store_spec);
  if (!db.ok()) return db.status();
  if (absl::Status migrated = (*db)->Migrate("learned", Migrations()); !migrated.ok()) {
    return migrated;
  }
  return std::unique_ptr<LearnedStore>(new LearnedStore(*std::move(db)));
}

absl::StatusOr<search::TimeObservations> LearnedStore::TimesOf(const std::string& robot) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> select =
      db_->Prepare("SELECT observations FROM robot_times WHERE robot = ?");
  if (!select.ok()) return select.status();
  select->Bind(1, robot);
  if (!select->Step()) {
    if (!select->status().ok()) return select->status();
    return search::TimeObservations();
  }
  return search::TimeObservations::Decode(select->Text(0));
}

absl::Status LearnedStore::AddTimes(const std::string& robot,
                                    const search::TimeObservations& episode) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  return store::InTransaction(*db_, [&]() -> absl::Status {
    search::TimeObservations merged;
    {
      absl::StatusOr<store::Statement> select =
          db_->Prepare("SELECT observations FROM robot_times WHERE robot = ?");
      if (!select.ok()) return select.status();
      select->Bind(1, robot);
      if (select->Step()) {
        absl::StatusOr<search::TimeObservations> stored =
            search::TimeObservations::Decode(select->Text(0));
        // An unreadable row is replaced rather than blocking every later episode's learning.
        if (stored.ok()) merged = *stored;
      } else if (!select->status().ok()) {
        return select->status();
      }
    }
    merged.Merge(episode);
    absl::StatusOr<store::Statement> upsert = db_->Prepare(
        "INSERT INTO robot_times (robot, observations, updated) VALUES (?, ?, ?) "
        "ON CONFLICT(robot) DO UPDATE SET observations = excluded.observations, "
        "updated = excluded.updated");
    if (!upsert.ok()) return upsert.status();
    upsert->Bind(1, robot).Bind(2, merged.Encode()).Bind(3, NowSeconds());
    return upsert->Run();
  });
}

absl::Status LearnedStore::AddEtaRecord(const std::string& robot,
                                        const search::EtaRecord& record) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> insert =
      db_->Prepare("INSERT INTO eta_records (robot, median, p90, actual) VALUES (?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, robot).Bind(2, record.median_s).Bind(3, record.p90_s).Bind(4, record.actual_s);
  return insert->Run();
}

absl::StatusOr<std::vector<search::EtaRecord>> LearnedStore::EtaRecords(const std::string& robot,
                                                                        int limit) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> select = db_->Prepare(
      "SELECT median, p90, actual FROM (SELECT median, p90, actual, id FROM eta_records WHERE "
      "robot = ? ORDER BY id DESC LIMIT ?) ORDER BY id");
  if (!select.ok()) return select.status();
  select->Bind(1, robot).Bind(2, static_cast<int64_t>(std::max(0, limit)));
  std::vector<search::EtaRecord> records;
  while (select->Step()) records.push_back({select->Double(0), select->Double(1), select->Double(2)});
  if (!select->status().ok()) return select->status();
  return records;
}

absl::Status LearnedStore::AddCalibrationSample(const std::string& episode_id,
                                                const search::CalibrationSample& sample) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> upsert = db_->Prepare(
      "INSERT INTO calibration_samples (episode_id, added, belief, true_waypoint, vain_searches) "
      "VALUES (?, ?, ?, ?, ?) ON CONFLICT(episode_id) DO UPDATE SET belief = excluded.belief, "
      "true_waypoint = excluded.true_waypoint, vain_searches = excluded.vain_searches");
  if (!upsert.ok()) return upsert.status();
  upsert->Bind(1, episode_id)
      .Bind(2, NowSeconds())
      .Bind(3, EncodeBelief(sample.belief))
      .Bind(4, sample.true_waypoint)
      .Bind(5, static_cast<int64_t>(std::max(0, sample.vain_searches)));
  return upsert->Run();
}

absl::StatusOr<std::vector<search::CalibrationSample>> LearnedStore::CalibrationSamples(
    int limit) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> select = db_->Prepare(
      "SELECT belief, true_waypoint, vain_searches FROM (SELECT belief, true_waypoint, "
      "vain_searches, added, rowid FROM calibration_samples ORDER BY added DESC, rowid DESC "
      "LIMIT ?) ORDER BY added, rowid");
  if (!select.ok()) return select.status();
  select->Bind(1, static_cast<int64_t>(std::max(0, limit)));
  std::vector<search::CalibrationSample> samples;
  while (select->Step()) {
    samples.push_back({DecodeBelief(select->Text(0)), select->Text(1),
                       static_cast<int>(select->Int(2))});
  }
  if (!select->status().ok()) return select->status();
  return samples;
}

LearnedTimes TimesToPriceWith(LearnedStore* store, const std::string& robot,
                              const search::TimeModel& defaults, bool learn) {
  LearnedTimes times;
  if (store != nullptr && learn) {
    absl::StatusOr<search::TimeObservations> stored = store->TimesOf(robot);
    if (stored.ok()) times.seen = *std::move(stored);
  }
  times.model = search::LearnedTimeModel(defaults, times.seen);
  return times;
}

void TimeModelToProto(const LearnedTimes& times, v1::TimeModel* out) {
  out->set_walk_speed_mps(times.model.walk_speed_mps);
  out->set_scan_seconds_per_stop(times.model.scan_seconds_per_stop);
  out->set_scan_seconds_per_object(times.model.scan_seconds_per_object);
  out->set_find_seconds(times.model.find_seconds);
  out->set_walks(times.seen.walks);
  out->set_scans(times.seen.scans);
  out->set_finds(times.seen.finds);
}

}  // namespace losae::orchestrator
