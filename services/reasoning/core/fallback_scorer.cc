#include "services/reasoning/core/fallback_scorer.h"

#include "absl/strings/str_cat.h"

namespace losae::reasoning {

FallbackScorer::FallbackScorer(std::shared_ptr<Scorer> primary, std::shared_ptr<Scorer> fallback,
                               OnLlmFailure mode, LlmObserver* observer)
    : primary_(std::move(primary)),
      fallback_(std::move(fallback)),
      mode_(mode),
      observer_(observer != nullptr ? observer : &NoLlmObserver()) {}

absl::StatusOr<ScoreResult> FallbackScorer::Degrade(
    const absl::Status& why, const std::function<absl::StatusOr<ScoreResult>()>& answer_offline) {
  if (mode_ == OnLlmFailure::kFail || fallback_ == nullptr) {
    return absl::UnavailableError(absl::StrCat("LLM scoring failed: ", why.message()));
  }
  absl::StatusOr<ScoreResult> fallback = answer_offline();
  if (!fallback.ok()) return fallback.status();
  fallback->degraded = true;
  fallback->degraded_reason = absl::StrCat(primary_->name(), " failed: ", why.message());
  observer_->Degraded();
  return fallback;
}

absl::StatusOr<ScoreResult> FallbackScorer::ScoreObjects(absl::string_view target,
                                                         const std::vector<std::string>& labels,
                                                         absl::Time deadline) {
  absl::StatusOr<ScoreResult> result = primary_->ScoreObjects(target, labels, deadline);
  if (result.ok()) return result;
  return Degrade(result.status(),
                 [&] { return fallback_->ScoreObjects(target, labels, deadline); });
}

absl::StatusOr<ScoreResult> FallbackScorer::ScoreObjectsInPlaces(
    absl::string_view target, const std::vector<std::string>& labels,
    const std::vector<std::vector<std::string>>& places, absl::Time deadline) {
  absl::StatusOr<ScoreResult> result =
      primary_->ScoreObjectsInPlaces(target, labels, places, deadline);
  if (result.ok()) return result;
  return Degrade(result.status(),
                 [&] { return fallback_->ScoreObjectsInPlaces(target, labels, places, deadline); });
}

absl::StatusOr<ScoreResult> FallbackScorer::ScoreRooms(absl::string_view target,
                                                       const std::vector<std::string>& rooms,
                                                       absl::Time deadline) {
  absl::StatusOr<ScoreResult> result = primary_->ScoreRooms(target, rooms, deadline);
  if (result.ok()) return result;
  return Degrade(result.status(), [&] { return fallback_->ScoreRooms(target, rooms, deadline); });
}

absl::StatusOr<SimilarityResult> FallbackScorer::Similarity(absl::string_view target,
                                                            const std::vector<std::string>& labels,
                                                            absl::Time deadline) {
  absl::StatusOr<SimilarityResult> result = primary_->Similarity(target, labels, deadline);
  if (result.ok() || fallback_ == nullptr) return result;
  absl::StatusOr<SimilarityResult> fallback = fallback_->Similarity(target, labels, deadline);
  if (!fallback.ok()) return fallback.status();
  if (result.status().code() != absl::StatusCode::kUnimplemented) {
    if (mode_ == OnLlmFailure::kFail) {
      return absl::UnavailableError(absl::StrCat("embeddings failed: ", result.status().message()));
    }
    fallback->degraded = true;
    fallback->degraded_reason = absl::StrCat("embeddings failed: ", result.status().message());
    observer_->Degraded();
  }
  return fallback;
}

}  // namespace losae::reasoning
