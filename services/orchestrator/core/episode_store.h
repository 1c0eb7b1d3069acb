// Every episode, in SQLite: the whole audit record (request, distribution, plans, stops,
// detections, events, outcome) as the Episode message, with its id, state and start for queries.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_STORE_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_STORE_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/sqlite/database.h"
#include "losae/v1/orchestrator.pb.h"

namespace losae::orchestrator {

bool IsTerminal(v1::EpisodeState state);

class EpisodeStore {
 public:
  static absl::StatusOr<std::unique_ptr<EpisodeStore>> Open(const std::string& path);

  absl::Status Save(const v1::Episode& episode);
  // NOT_FOUND naming the id.
  absl::StatusOr<v1::Episode> Get(const std::string& id);
  // Newest first, without their events; state UNSPECIFIED = all.
  absl::StatusOr<std::vector<v1::Episode>> List(int limit, v1::EpisodeState state);
  // Episodes left running by a previous process become FAILED "interrupted"; returns how many.
  absl::StatusOr<int> MarkInterrupted();

 private:
  explicit EpisodeStore(std::unique_ptr<sqlite::Database> db) : db_(std::move(db)) {}
  std::unique_ptr<sqlite::Database> db_;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_STORE_H_
