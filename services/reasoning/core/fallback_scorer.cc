#include "services/reasoning/core/fallback_scorer.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"

namespace losae::reasoning {

absl::Time FallbackScorer::PrimaryDeadline(absl::Time deadline) const {
  if (fallback_ == nullptr || mode_ == OnLlmFailure::kFail || deadline == absl::InfiniteFuture())
    return deadline;
  // The offline answer takes milliseconds: an LLM that hangs leaves time for it, so the caller
  // gets the degraded answer the API promises instead of DEADLINE_EXCEEDED.
  const absl::Duration left = deadline - absl::Now();
  const absl::Duration reserve =
      std::clamp(left / 5, absl::Milliseconds(300), absl::Seconds(3));
  return deadline - reserve;
}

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

absl::StatusOr<ScoreResult> FallbackScorer::FillFailedLabels(
    ScoreResult answer, const std::function<absl::StatusOr<ScoreResult>()>& answer_offline) {
  std::vector<std::string> failed;
  std::string first_error;
  for (const LabelScore& s : answer.scores) {
    if (s.error.empty()) continue;
    failed.push_back(s.label);
    if (first_error.empty()) first_error = s.error;
  }
  if (failed.empty()) return answer;
  const std::string why = absl::StrCat(
      primary_->name(), " failed for ", failed.size(), " of ", answer.scores.size(), " labels (",
      absl::StrJoin(failed.begin(), failed.begin() + std::min<size_t>(failed.size(), 5), ", "),
      failed.size() > 5 ? ", ..." : "", "): ", first_error);
  if (mode_ == OnLlmFailure::kFail || fallback_ == nullptr) {
    return absl::UnavailableError(absl::StrCat("LLM scoring failed: ", why));
  }
  absl::StatusOr<ScoreResult> offline = answer_offline();
  if (!offline.ok() || offline->scores.size() != answer.scores.size()) {
    return absl::UnavailableError(absl::StrCat("LLM scoring failed: ", why));
  }
  double failed_share = 0;
  for (size_t i = 0; i < answer.scores.size(); ++i) {
    if (!answer.scores[i].error.empty()) failed_share += offline->scores[i].probability;
  }
  for (size_t i = 0; i < answer.scores.size(); ++i) {
    LabelScore& s = answer.scores[i];
    if (s.error.empty()) {
      s.probability *= 1 - failed_share;
    } else {
      s.probability = offline->scores[i].probability;
      s.answer = absl::StrCat("(offline: ", s.error, ")");
    }
  }
  answer.degraded = true;
  answer.degraded_reason = absl::StrCat(why, "; their probabilities are the offline scorer's");
  observer_->Degraded();
  return answer;
}

absl::StatusOr<ScoreResult> FallbackScorer::Answer(
    const std::function<absl::StatusOr<ScoreResult>()>& primary,
    const std::function<absl::StatusOr<ScoreResult>()>& fallback) {
  absl::StatusOr<ScoreResult> result = primary();
  if (result.ok()) return FillFailedLabels(*std::move(result), fallback);
  return Degrade(result.status(), fallback);
}

absl::StatusOr<ScoreResult> FallbackScorer::ScoreObjects(absl::string_view target,
                                                         const std::vector<std::string>& labels,
                                                         absl::Time deadline) {
  return Answer([&] { return primary_->ScoreObjects(target, labels, PrimaryDeadline(deadline)); },
                [&] { return fallback_->ScoreObjects(target, labels, deadline); });
}

absl::StatusOr<ScoreResult> FallbackScorer::ScoreObjectsInPlaces(
    absl::string_view target, const std::vector<std::string>& labels,
    const std::vector<std::vector<std::string>>& places, absl::Time deadline) {
  return Answer([&] { return primary_->ScoreObjectsInPlaces(target, labels, places, PrimaryDeadline(deadline)); },
                [&] { return fallback_->ScoreObjectsInPlaces(target, labels, places, deadline); });
}

absl::StatusOr<ScoreResult> FallbackScorer::ScoreRooms(absl::string_view target,
                                                       const std::vector<std::string>& rooms,
                                                       absl::Time deadline) {
  return Answer([&] { return primary_->ScoreRooms(target, rooms, PrimaryDeadline(deadline)); },
                [&] { return fallback_->ScoreRooms(target, rooms, deadline); });
}

absl::StatusOr<SimilarityResult> FallbackScorer::Similarity(absl::string_view target,
                                                            const std::vector<std::string>& labels,
                                                            absl::Time deadline) {
  absl::StatusOr<SimilarityResult> result =
      primary_->Similarity(target, labels, PrimaryDeadline(deadline));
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
