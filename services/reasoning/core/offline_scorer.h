// The embedded scorer: semantic relatedness from GloVe word vectors and WordNet, no network.
// Deterministic. Its distribution means what the LLM's does: normalised over the seen labels.
#ifndef LOSAE_SERVICES_REASONING_CORE_OFFLINE_SCORER_H_
#define LOSAE_SERVICES_REASONING_CORE_OFFLINE_SCORER_H_

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "services/reasoning/core/embeddings.h"
#include "services/reasoning/core/scorer.h"
#include "services/reasoning/core/wordnet.h"

namespace losae::reasoning {

// The weights were fixed from first principles before the scorer was run on any trial, and are
// not fitted to the worlds' trials: distributional similarity (GloVe) carries most of the signal
// of "found near"; WordNet's taxonomy (Wu-Palmer) adds "same kind of thing" (tools near tools);
// gloss overlap adds function words shared by definitions ("water", "garden").
struct OfflineScorerConfig {
  double embedding_weight = 0.55;
  double taxonomy_weight = 0.30;
  double gloss_weight = 0.15;
  // A label's vector: this much weight on the head noun, the rest shared by its modifiers.
  double head_weight = 0.65;
  // probability ∝ exp(relatedness / temperature).
  double temperature = 0.1;
  // Hubness correction (CSLS, Conneau et al. 2018): a seen label related to everything (a
  // "shovel" on a farm) is discounted by this times its mean relatedness to its k nearest other
  // seen labels. 0 turns it off; 0.5 and k = 10 are CSLS's published constants. It is on because
  // it raised top-3 on the development set (services/reasoning/testing/dev_relations.json, 15 →
  // 18 of 24), the only data settings are chosen on; see tools/bench.sh reasoning.
  double hubness_weight = 0.5;
  int hubness_neighbours = 10;

  absl::Status Validate() const;
};

class OfflineScorer final : public Scorer {
 public:
  // Either may be null: the scorer then uses what it has (WordNet alone, or vectors alone).
  OfflineScorer(std::shared_ptr<const Embeddings> embeddings, std::shared_ptr<const WordNet> wordnet,
                OfflineScorerConfig config = {});
  static absl::StatusOr<std::unique_ptr<OfflineScorer>> Load(
      const std::string& embeddings_path, const std::string& wordnet_dir,
      OfflineScorerConfig config = {});

  absl::string_view name() const override { return "offline"; }
  std::string model() const override { return "glove-6b-100d+wordnet-3.0"; }
  absl::StatusOr<ScoreResult> ScoreObjects(absl::string_view target,
                                           const std::vector<std::string>& labels,
                                           absl::Time deadline) override;
  absl::StatusOr<ScoreResult> ScoreRooms(absl::string_view target,
                                         const std::vector<std::string>& rooms,
                                         absl::Time deadline) override;
  absl::StatusOr<SimilarityResult> Similarity(absl::string_view target,
                                              const std::vector<std::string>& labels,
                                              absl::Time deadline) override;

  // Relatedness in about [-0.5, 1]; exposed for tests and the evaluation report.
  double Relatedness(absl::string_view a, absl::string_view b) const;
  // Cosine of the two labels' vectors.
  double EmbeddingSimilarity(absl::string_view a, absl::string_view b) const;
  // A label's vector (head noun and modifiers); empty when no word is known.
  std::vector<float> LabelVector(absl::string_view label) const;

 private:
  std::vector<uint32_t> LabelSenses(absl::string_view label) const;
  std::vector<std::string> GlossWords(const std::vector<uint32_t>& senses) const;

  // What a label contributes to every comparison, computed once per label and kept.
  struct Features {
    std::vector<float> vector;
    std::vector<WordNet::AncestorMap> ancestors;  // of its first senses
    std::vector<std::string> gloss;               // sorted, stemmed content words
  };
  std::shared_ptr<const Features> FeaturesOf(absl::string_view label) const;
  double Relatedness(const Features& a, const Features& b) const;
  absl::StatusOr<ScoreResult> Distribution(absl::string_view target,
                                           const std::vector<std::string>& labels) const;

  std::shared_ptr<const Embeddings> embeddings_;
  std::shared_ptr<const WordNet> wordnet_;
  OfflineScorerConfig config_;
  mutable std::mutex features_mu_;
  mutable absl::flat_hash_map<std::string, std::shared_ptr<const Features>> features_;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_OFFLINE_SCORER_H_
