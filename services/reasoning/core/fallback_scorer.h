// When the LLM fails after its retries (or the breaker is open): either fail the call
// (UNAVAILABLE) or answer from the offline scorer, marked degraded with the reason. When only
// some labels fail, they take the offline scorer's probabilities (their share of the offline
// distribution, the LLM's keeping its proportions among the rest), never 0: a label left at 0
// would drop its waypoints from the search.
#ifndef LOSAE_SERVICES_REASONING_CORE_FALLBACK_SCORER_H_
#define LOSAE_SERVICES_REASONING_CORE_FALLBACK_SCORER_H_

#include <functional>
#include <memory>

#include "services/reasoning/core/llm_observer.h"
#include "services/reasoning/core/scorer.h"

namespace losae::reasoning {

enum class OnLlmFailure { kFallback, kFail };

class FallbackScorer final : public Scorer {
 public:
  FallbackScorer(std::shared_ptr<Scorer> primary, std::shared_ptr<Scorer> fallback,
                 OnLlmFailure mode, LlmObserver* observer = nullptr);
  absl::string_view name() const override { return primary_->name(); }
  std::string model() const override { return primary_->model(); }
  absl::StatusOr<ScoreResult> ScoreObjects(absl::string_view target,
                                           const std::vector<std::string>& labels,
                                           absl::Time deadline) override;
  absl::StatusOr<ScoreResult> ScoreObjectsInPlaces(
      absl::string_view target, const std::vector<std::string>& labels,
      const std::vector<std::vector<std::string>>& places, absl::Time deadline) override;
  absl::StatusOr<ScoreResult> ScoreRooms(absl::string_view target,
                                         const std::vector<std::string>& rooms,
                                         absl::Time deadline) override;
  // No embeddings endpoint configured is not a failure: GloVe answers, not degraded.
  absl::StatusOr<SimilarityResult> Similarity(absl::string_view target,
                                              const std::vector<std::string>& labels,
                                              absl::Time deadline) override;

 private:
  absl::StatusOr<ScoreResult> Degrade(const absl::Status& why,
                                      const std::function<absl::StatusOr<ScoreResult>()>& fallback);
  // The primary's answer, its failed labels filled from `fallback`.
  absl::StatusOr<ScoreResult> FillFailedLabels(
      ScoreResult answer, const std::function<absl::StatusOr<ScoreResult>()>& fallback);
  // The primary's share of the caller's deadline: the rest is kept for the offline answer.
  absl::Time PrimaryDeadline(absl::Time deadline) const;
  absl::StatusOr<ScoreResult> Answer(const std::function<absl::StatusOr<ScoreResult>()>& primary,
                                     const std::function<absl::StatusOr<ScoreResult>()>& fallback);

  std::shared_ptr<Scorer> primary_;
  std::shared_ptr<Scorer> fallback_;
  OnLlmFailure mode_;
  LlmObserver* observer_;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_FALLBACK_SCORER_H_
