// Every episode, in the store (SQLite, or PostgreSQL shared by a fleet): the whole audit record
// (request, distribution, plans, stops, detections, events, outcome) as the Episode message, with
// its id, state and start for queries; and the robot's map as last read, for pictures drawn while
// the robot is not taken.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_STORE_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_STORE_H_

#include <condition_variable>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "common/store/database.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/read_cache.h"

namespace losae::orchestrator {

// Episode.started as the store keeps it (and orders by).
double StartedSeconds(const v1::Episode& episode);
bool IsTerminal(v1::EpisodeState state);

class EpisodeStore {
 public:
  // `store_spec` as store::Open takes it. `owner` names the orchestrator (its robot): the
  // episodes it saves are marked with it, and MarkInterrupted touches only those (and the ones
  // saved before episodes had owners).
  static absl::StatusOr<std::unique_ptr<EpisodeStore>> Open(const std::string& store_spec,
                                                            const std::string& owner = "");
  ~EpisodeStore();

  // Upserts the whole record. While the store is unreachable (UNAVAILABLE) the newest record of
  // each episode is kept in memory (unless `keep_until_back` is false: an episode about to be
  // refused), returned by Get, and written by the next call that reaches the store or, without
  // one, by a retry each second.
  absl::Status Save(const v1::Episode& episode, bool keep_until_back = true);
  // How many episodes wait to be written (after trying once more).
  int Unsaved();
  // NOT_FOUND naming the id.
  absl::StatusOr<v1::Episode> Get(const std::string& id);
  // Newest first, without their events; state UNSPECIFIED = all.
  absl::StatusOr<std::vector<v1::Episode>> List(int limit, v1::EpisodeState state);
  struct Query {
    int limit = 50;
    v1::EpisodeState state = v1::EPISODE_STATE_UNSPECIFIED;  // = all
    std::string target;                                      // empty = all
    // Seconds since the epoch: started_after <= started < started_before.
    double started_after = -1e300;
    double started_before = 1e300;
    // Only episodes after this one in the newest-first order (the last of the previous page).
    bool after_set = false;
    double after_started = 0;
    std::string after_id;
  };
  absl::StatusOr<std::vector<v1::Episode>> List(const Query& query);
  // This owner's episodes left running by a previous process become FAILED "interrupted";
  // returns how many.
  absl::StatusOr<int> MarkInterrupted();

  // The robot's map (waypoints with rooms, edges), replacing the one before; nullopt until one
  // was saved.
  absl::Status SaveMap(const v1::WaypointGraph& map);
  absl::StatusOr<std::optional<v1::WaypointGraph>> LoadMap();

 private:
  EpisodeStore(std::unique_ptr<store::Database> db, std::string owner);
  // Under the database's mutex.
  absl::Status Upsert(const v1::Episode& episode);
  absl::Status FlushUnsaved();
  // The retries: until nothing waits or the store closes.
  void FlushLoop();
  std::unique_ptr<store::Database> db_;
  const std::string owner_;
  std::map<std::string, v1::Episode> unsaved_;  // by id
  std::thread flusher_;
  std::condition_variable flusher_wake_;
  bool flushing_ = false;
  bool closing_ = false;
  // Whole records by id, and list pages by query.
  ReadCache<v1::Episode> records_;
  ReadCache<std::vector<v1::Episode>> summaries_;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_STORE_H_
