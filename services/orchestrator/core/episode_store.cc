#include "services/orchestrator/core/episode_store.h"

#include <chrono>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/util/time_util.h"
#include "services/orchestrator/core/proto_time.h"

namespace losae::orchestrator {
namespace {

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS episodes (
  id TEXT PRIMARY KEY, state {INT} NOT NULL, target TEXT, method TEXT, started {REAL}, record {BLOB} NOT NULL);
CREATE INDEX IF NOT EXISTS episodes_started ON episodes(started);
CREATE TABLE IF NOT EXISTS robot_map (id {INT} PRIMARY KEY CHECK (id = 1), graph {BLOB} NOT NULL);
)sql";

// Version 1 is the schema as it stood when versions began (a SQLite file from before lists
// read a summary gets the column); version 2 says which orchestrator ran each episode, so that
// one restarting on a shared store marks only its own episodes interrupted.
const std::vector<store::Migration>& Migrations() {
  static const auto* migrations = new std::vector<store::Migration>{
      {1, "episodes with their summaries, the robot's map",
       [](store::Database& db) {
         if (absl::Status made = db.Exec(db.Dialect(kSchema)); !made.ok()) return made;
         return db.AddColumnIfMissing("episodes", "summary", "{BLOB}");
       }},
      {2, "the orchestrator that ran each episode",
       [](store::Database& db) { return db.AddColumnIfMissing("episodes", "owner", "TEXT"); }}};
  return *migrations;
}

}  // namespace

double StartedSeconds(const v1::Episode& episode) {
  return static_cast<double>(
             google::protobuf::util::TimeUtil::TimestampToMicroseconds(episode.started())) /
         1e6;
}

bool IsTerminal(v1::EpisodeState state) {
  return state == v1::EPISODE_STATE_SUCCEEDED || state == v1::EPISODE_STATE_NOT_FOUND ||
         state == v1::EPISODE_STATE_FAILED || state == v1::EPISODE_STATE_CANCELLED;
}

absl::StatusOr<std::unique_ptr<EpisodeStore>> EpisodeStore::Open(const std::string& store_spec,
                                                                 const std::string& owner) {
  absl::StatusOr<std::unique_ptr<store::Database>> db = store::Open(store_spec);
  if (!db.ok()) return db.status();
  if (absl::Status migrated = (*db)->Migrate("episodes", Migrations()); !migrated.ok()) {
    return migrated;
  }
  return std::unique_ptr<EpisodeStore>(new EpisodeStore(*std::move(db), owner));
}

EpisodeStore::EpisodeStore(std::unique_ptr<store::Database> db, std::string owner)
    : db_(std::move(db)), owner_(std::move(owner)) {
  if (db_->SharedWithOtherProcesses()) {
    records_.Disable();
    summaries_.Disable();
  }
}

absl::Status EpisodeStore::Upsert(const v1::Episode& episode) {
  std::string bytes, summary_bytes;
  v1::Episode summary = episode;
  summary.clear_events();
  if (!episode.SerializeToString(&bytes) || !summary.SerializeToString(&summary_bytes)) {
    return absl::InternalError("cannot serialise the episode");
  }
  absl::StatusOr<store::Statement> upsert = db_->Prepare(
      "INSERT INTO episodes (id, state, target, method, started, record, summary, owner) VALUES "
      "(?, ?, ?, ?, ?, ?, ?, ?) "
      "ON CONFLICT(id) DO UPDATE SET state = excluded.state, record = excluded.record, summary = "
      "excluded.summary");
  if (!upsert.ok()) return upsert.status();
  upsert->Bind(1, episode.id())
      .Bind(2, static_cast<int64_t>(episode.state()))
      .Bind(3, episode.request().target_label())
      .Bind(4, episode.request().method())
      .Bind(5, StartedSeconds(episode))
      .BindBlob(6, bytes)
      .BindBlob(7, summary_bytes)
      .Bind(8, owner_);
  return upsert->Run();
}

absl::Status EpisodeStore::FlushUnsaved() {
  for (auto it = unsaved_.begin(); it != unsaved_.end();) {
    if (absl::Status s = Upsert(it->second); !s.ok()) return s;
    it = unsaved_.erase(it);
  }
  return absl::OkStatus();
}

absl::Status EpisodeStore::Save(const v1::Episode& episode, bool keep_until_back) {
  std::lock_guard<std::mutex> lock(db_->mutex());
  records_.Invalidate();
  summaries_.Invalidate();
  absl::Status saved = FlushUnsaved();
  if (saved.ok()) saved = Upsert(episode);
  if (saved.ok()) return saved;
  if (saved.code() != absl::StatusCode::kUnavailable || !keep_until_back) return saved;
  // The store is away (a database server restarting): the newest record waits here and is
  // written by the next call that reaches the store, or by the retries, so an episode that ends
  // meanwhile still ends in its right state.
  unsaved_[episode.id()] = episode;
  if (!flushing_) {
    if (flusher_.joinable()) flusher_.join();  // the last one is past its lock, returning
    flushing_ = true;
    flusher_ = std::thread(&EpisodeStore::FlushLoop, this);
  }
  return absl::UnavailableError(
      absl::StrCat(saved.message(), " (the episode is kept until the store is back; ",
                   unsaved_.size(), " waiting)"));
}

void EpisodeStore::FlushLoop() {
  std::unique_lock<std::mutex> lock(db_->mutex());
  while (!closing_ && !unsaved_.empty()) {
    flusher_wake_.wait_for(lock, std::chrono::seconds(1));
    if (closing_) break;
    if (FlushUnsaved().ok()) {
      records_.Invalidate();
      summaries_.Invalidate();
    }
  }
  flushing_ = false;
}

EpisodeStore::~EpisodeStore() {
  {
    std::lock_guard<std::mutex> lock(db_->mutex());
    closing_ = true;
  }
  flusher_wake_.notify_all();
  if (flusher_.joinable()) flusher_.join();
}

int EpisodeStore::Unsaved() {
  std::lock_guard<std::mutex> lock(db_->mutex());
  (void)FlushUnsaved();
  return static_cast<int>(unsaved_.size());
}

absl::Status EpisodeStore::SaveMap(const v1::WaypointGraph& map) {
  std::string bytes;
  if (!map.SerializeToString(&bytes)) return absl::InternalError("cannot serialise the map");
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> upsert = db_->Prepare(
      "INSERT INTO robot_map (id, graph) VALUES (1, ?) ON CONFLICT(id) DO UPDATE SET graph = "
      "excluded.graph");
  if (!upsert.ok()) return upsert.status();
  upsert->BindBlob(1, bytes);
  return upsert->Run();
}

absl::StatusOr<std::optional<v1::WaypointGraph>> EpisodeStore::LoadMap() {
  std::lock_guard<std::mutex> lock(db_->mutex());
  absl::StatusOr<store::Statement> select = db_->Prepare("SELECT graph FROM robot_map");
  if (!select.ok()) return select.status();
  if (!select->Step()) {
    if (!select->status().ok()) return select->status();
    return std::nullopt;
  }
  v1::WaypointGraph map;
  if (!map.ParseFromString(select->Text(0)))
    return absl::DataLossError("the stored map is corrupt");
  return map;
}

absl::StatusOr<v1::Episode> EpisodeStore::Get(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(db_->mutex());
    if (!unsaved_.empty() && FlushUnsaved().ok()) records_.Invalidate();
    if (auto waiting = unsaved_.find(id); waiting != unsaved_.end()) return waiting->second;
  }
  return records_.Read(id, db_->mutex(), [&]() -> absl::StatusOr<v1::Episode> {
    absl::StatusOr<store::Statement> select =
        db_->Prepare("SELECT record FROM episodes WHERE id = ?");
    if (!select.ok()) return select.status();
    select->Bind(1, id);
    if (!select->Step()) {
      if (!select->status().ok()) return select->status();
      return absl::NotFoundError(absl::StrCat("no episode \"", id, "\""));
    }
    v1::Episode episode;
    if (!episode.ParseFromString(select->Text(0)))
      return absl::DataLossError(absl::StrCat("episode ", id, " is corrupt"));
    return episode;
  });
}

absl::StatusOr<std::vector<v1::Episode>> EpisodeStore::List(int limit, v1::EpisodeState state) {
  Query query;
  query.limit = limit;
  query.state = state;
  return List(query);
}

absl::StatusOr<std::vector<v1::Episode>> EpisodeStore::List(const Query& query) {
  const std::string key = absl::StrCat(
      query.limit, "|", query.state, "|", query.target.size(), ":", query.target, "|",
      absl::StrFormat("%a|%a|%d|%a|", query.started_after, query.started_before,
                      query.after_set ? 1 : 0, query.after_started),
      query.after_id);
  {
    std::lock_guard<std::mutex> lock(db_->mutex());
    if (!unsaved_.empty() && FlushUnsaved().ok()) summaries_.Invalidate();
  }
  return summaries_.Read(key, db_->mutex(), [&]() -> absl::StatusOr<std::vector<v1::Episode>> {
    absl::StatusOr<store::Statement> select = db_->Prepare(
        "SELECT coalesce(summary, record) FROM episodes WHERE (?1 = 0 OR state = ?1) AND "
        "(?2 = '' OR target = ?2) AND started >= ?3 AND started < ?4 AND "
        "(?5 = 0 OR started < ?6 OR (started = ?6 AND id < ?7)) "
        "ORDER BY started DESC, id DESC LIMIT ?8");
    if (!select.ok()) return select.status();
    select->Bind(1, static_cast<int64_t>(query.state))
        .Bind(2, query.target)
        .Bind(3, query.started_after)
        .Bind(4, query.started_before)
        .Bind(5, static_cast<int64_t>(query.after_set ? 1 : 0))
        .Bind(6, query.after_started)
        .Bind(7, query.after_id)
        .Bind(8, static_cast<int64_t>(query.limit));
    std::vector<v1::Episode> out;
    while (select->Step()) {
      v1::Episode episode;
      if (!episode.ParseFromString(select->Text(0))) continue;
      episode.clear_events();
      out.push_back(std::move(episode));
    }
    if (!select->status().ok()) return select->status();
    return out;
  });
}

absl::StatusOr<int> EpisodeStore::MarkInterrupted() {
  std::vector<v1::Episode> running;
  {
    std::lock_guard<std::mutex> lock(db_->mutex());
    absl::StatusOr<store::Statement> select = db_->Prepare(
        "SELECT record FROM episodes WHERE state NOT IN (8, 9, 10, 11) AND (owner = ? "
        "OR owner IS NULL OR owner = '')");
    if (!select.ok()) return select.status();
    select->Bind(1, owner_);
    while (select->Step()) {
      v1::Episode episode;
      if (episode.ParseFromString(select->Text(0))) running.push_back(std::move(episode));
    }
    if (!select->status().ok()) return select->status();
  }
  for (v1::Episode& episode : running) {
    episode.set_state(v1::EPISODE_STATE_FAILED);
    episode.set_failure_reason("interrupted");
    *episode.mutable_finished() = NowTimestamp();
    v1::EpisodeEvent* event = episode.add_events();
    event->set_episode_id(episode.id());
    event->set_state(v1::EPISODE_STATE_FAILED);
    event->set_message("interrupted: the orchestrator restarted while this episode ran");
    event->set_failure_reason("interrupted");
    event->set_sequence(episode.events_size());
    *event->mutable_time() = episode.finished();
    if (absl::Status s = Save(episode); !s.ok()) return s;
  }
  return static_cast<int>(running.size());
}

}  // namespace losae::orchestrator
