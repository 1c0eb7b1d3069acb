// The Scorer interface: p(target | seen object) for each seen label (paper eq. 1), room
// probabilities and embedding similarity. Backends are chosen by name (see scorer_factory.h).
#ifndef LOSAE_SERVICES_REASONING_CORE_SCORER_H_
#define LOSAE_SERVICES_REASONING_CORE_SCORER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace losae::reasoning {

struct LabelScore {
  std::string label;
  // Normalised over the labels of the query.
  double probability = 0;
  // log p(x_t | x_s): the mean token log-probability of the answer (offline: relatedness / T).
  double mean_logprob = 0;
  std::string answer;
  bool cached = false;
  int token_count = 0;
  // Set when this label could not be scored (probability 0).
  std::string error;
};

struct ScoreResult {
  std::vector<LabelScore> scores;
  std::string backend;
  std::string model;
  bool degraded = false;
  std::string degraded_reason;
};

struct LabelSimilarity {
  std::string label;
  double similarity = 0;
};

struct SimilarityResult {
  std::vector<LabelSimilarity> similarities;
  std::string backend;
  std::string model;
  bool degraded = false;
  std::string degraded_reason;
};

class Scorer {
 public:
  virtual ~Scorer() = default;
  virtual absl::string_view name() const = 0;
  virtual std::string model() const = 0;
  // `labels` are distinct and validated; results come back in the same order. Calls end by
  // `deadline`.
  virtual absl::StatusOr<ScoreResult> ScoreObjects(absl::string_view target,
                                                   const std::vector<std::string>& labels,
                                                   absl::Time deadline) = 0;
  // The same with context: `places` are groups of the labels remembered together (a waypoint's
  // objects). Backends that cannot use it (the LLM's paper prompts) ignore it.
  virtual absl::StatusOr<ScoreResult> ScoreObjectsInPlaces(
      absl::string_view target, const std::vector<std::string>& labels,
      const std::vector<std::vector<std::string>>& places, absl::Time deadline) {
    (void)places;
    return ScoreObjects(target, labels, deadline);
  }
  virtual absl::StatusOr<ScoreResult> ScoreRooms(absl::string_view target,
                                                 const std::vector<std::string>& rooms,
                                                 absl::Time deadline) = 0;
  virtual absl::StatusOr<SimilarityResult> Similarity(absl::string_view target,
                                                      const std::vector<std::string>& labels,
                                                      absl::Time deadline) = 0;
  // True when a label's score depends on which other labels were asked with it (one prompt over
  // all of them): a cache must then keep whole answers, not labels.
  virtual bool ScoresDependOnTheSet() const { return false; }
};

// Eq. 1: probability_i = exp(mean_logprob_i) / Σ_j exp(mean_logprob_j) over the labels without an
// error (computed stably). UNAVAILABLE when no label could be scored.
absl::Status NormalizeScores(std::vector<LabelScore>& scores);

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_SCORER_H_
