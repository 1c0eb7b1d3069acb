// A persistent cache of LLM answers in SQLite (WAL), keyed by backend, model, prompt-template hash,
// kind (object or room), target and seen label. A hit skips the request; it survives restarts; in
// cache-only mode it replays recorded scores for reproducible evaluation without a network.
#ifndef LOSAE_SERVICES_REASONING_CORE_SCORE_CACHE_H_
#define LOSAE_SERVICES_REASONING_CORE_SCORE_CACHE_H_

#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "services/reasoning/core/llm_observer.h"
#include "services/reasoning/core/scorer.h"

struct sqlite3;

namespace losae::reasoning {

struct CacheKey {
  std::string backend;
  std::string model;
  std::string template_hash;
  std::string kind;  // "object" or "room"
  std::string target;
  std::string label;
};

struct CachedAnswer {
  double mean_logprob = 0;
  std::string answer;
  int token_count = 0;
};

class ScoreCache {
 public:
  static absl::StatusOr<std::unique_ptr<ScoreCache>> Open(const std::string& path);
  ~ScoreCache();
  ScoreCache(const ScoreCache&) = delete;
  ScoreCache& operator=(const ScoreCache&) = delete;

  absl::StatusOr<std::optional<CachedAnswer>> Get(const CacheKey& key);
  absl::Status Put(const CacheKey& key, const CachedAnswer& answer);
  absl::StatusOr<long> Size();

 private:
  explicit ScoreCache(sqlite3* db) : db_(db) {}
  std::mutex mu_;
  sqlite3* db_;
};

// Serves what the cache has and asks `inner` only for the rest (in one batch); stores answers
// without errors. With cache_only, misses become per-label errors instead of requests.
class CachingScorer final : public Scorer {
 public:
  CachingScorer(std::shared_ptr<Scorer> inner, std::shared_ptr<ScoreCache> cache,
                std::string template_hash, bool cache_only, LlmObserver* observer = nullptr);

  absl::string_view name() const override { return cache_only_ ? "cache" : inner_->name(); }
  std::string model() const override { return inner_->model(); }
  bool ScoresDependOnTheSet() const override { return inner_->ScoresDependOnTheSet(); }
  absl::StatusOr<ScoreResult> ScoreObjects(absl::string_view target,
                                           const std::vector<std::string>& labels,
                                           absl::Time deadline) override;
  absl::StatusOr<ScoreResult> ScoreRooms(absl::string_view target,
                                         const std::vector<std::string>& rooms,
                                         absl::Time deadline) override;
  absl::StatusOr<SimilarityResult> Similarity(absl::string_view target,
                                              const std::vector<std::string>& labels,
                                              absl::Time deadline) override {
    return inner_->Similarity(target, labels, deadline);
  }

 private:
  absl::StatusOr<ScoreResult> Score(absl::string_view kind, absl::string_view target,
                                    const std::vector<std::string>& labels, absl::Time deadline);

  std::shared_ptr<Scorer> inner_;
  std::shared_ptr<ScoreCache> cache_;
  std::string template_hash_;
  bool cache_only_;
  LlmObserver* observer_;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_SCORE_CACHE_H_
