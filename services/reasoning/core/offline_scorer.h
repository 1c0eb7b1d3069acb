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

// The kinds of evidence that two labels belong together, each in about [0, 1].
struct RelatednessParts {
  double embedding = 0;   // cosine of the GloVe vectors (head noun and modifiers)
  double taxonomy = 0;    // Wu-Palmer: the same kind of thing (tools near tools)
  double gloss = 0;       // shared words of the definitions and their hypernyms
  double lexical = 0;     // shared words of the labels ("compost bin" / "compost fork"), but
                          // for the two head nouns: what a label's words say it is for
  double same_head = 0;   // the same head noun ("feed bag" / "produce bags"): the same kind of
                          // thing, which is not where one keeps the other
  double definition = 0;  // one named in the other's definition ("nail: ... hammered into")
  double part = 0;        // WordNet meronymy: one is a part or member of the other, or both of one
  double domain = 0;      // a shared WordNet domain ("carpentry", "farming"), or one is the other's
};

// The defaults are what `losae-tune-offline` chose on the development set
// (services/reasoning/testing/dev_pairs.json, 123 pairs on six farms), never on the worlds'
// trials: top-1 66/123 and top-3 88/123 there (leave-one-farm-out 0.49 and 0.67). Shared words
// count apart from a shared head noun since stop 25: the development set's near pairs share
// modifiers ("compost fork" by the "compost bin": 23 of its near pairs) and never a head (its two
// same-head pairs are not near), and with the head's weight free the tuner weighs definitions,
// glosses and domains differently (the choice before the split: taxonomy 0.15, gloss 0,
// definition 0.9, domain 0, hubness 0, top-1 66, top-3 87). Meronymy earns nothing.
struct OfflineScorerConfig {
  double embedding_weight = 0.55;  // the unit of scale; the tuner does not vary it
  double taxonomy_weight = 0;
  double gloss_weight = 0.3;
  double lexical_weight = 1.2;
  double same_head_weight = 0;
  double definition_weight = 0.3;
  double part_weight = 0;
  double domain_weight = 0.3;
  // Context: a label remembered in a place (a waypoint's objects) gains this times the best
  // relatedness found in that place, so a target is scored against a neighbourhood with a
  // purpose (a workshop), not against one object alone.
  double place_weight = 0.25;
  // A label's vector: this much weight on the head noun, the rest shared by its modifiers.
  double head_weight = 0.65;
  // probability ∝ exp(relatedness / temperature). This and uniform_mix are calibrated by the
  // tuner on held-out development farms, by the searches they lead to on layouts of those farms
  // (losae-tune-offline): 0.20 and 0.20 find the target in 99.6 % of held-out searches with the
  // least mean time (120 s), where 0.15 and 0.10, chosen when the tuner asked only whether the
  // near label lay inside the 95 % of mass sorted by probability, find it in 97.3 % (123 s).
  double temperature = 0.20;
  // Hubness correction (CSLS, Conneau et al. 2018): a seen label related to everything (a
  // "shovel" on a farm) is discounted by this times its mean relatedness to its k nearest other
  // seen labels. 0 turns it off (0.5 and k = 10 are CSLS's constants).
  double hubness_weight = 0.25;
  int hubness_neighbours = 10;
  // The distribution is mixed with the uniform one by this much: no seen label is ever all but
  // ruled out, since the scorer's first choice is wrong about half the time on unseen farms and a
  // search gives up once it has covered most of the mass.
  double uniform_mix = 0.2;

  absl::Status Validate() const;
};

// Relatedness of two labels from their parts, as weighted by `config`.
double CombineParts(const RelatednessParts& parts, const OfflineScorerConfig& config);

// The scores (relatedness / temperature, before normalisation) of n seen labels for one target,
// from the parts of (target, label i), of (label i, label j) (n × n, the diagonal unused), and
// the places: groups of label indices remembered together. Pure, so the tuner can try many
// configurations on parts computed once.
std::vector<double> CombinedScores(const std::vector<RelatednessParts>& to_target,
                                   const std::vector<std::vector<RelatednessParts>>& between,
                                   const std::vector<std::vector<int>>& places,
                                   const OfflineScorerConfig& config);
// The same from the hubness penalty of each label (empty when the correction is off), which
// depends only on the seen labels and so is computed once per memory, not once per target.
std::vector<double> CombinedScores(const std::vector<RelatednessParts>& to_target,
                                   const std::vector<double>& hubness_penalty,
                                   const std::vector<std::vector<int>>& places,
                                   const OfflineScorerConfig& config);
// CSLS's penalty before its weight: each label's mean relatedness to its k most related others,
// from the n × n matrix of combined relatedness between seen labels (the diagonal unused).
std::vector<double> HubnessPenalties(const std::vector<std::vector<double>>& related, int k);

class OfflineScorer final : public Scorer {
 public:
  // Either may be null: the scorer then uses what it has (WordNet alone, or vectors alone).
  OfflineScorer(std::shared_ptr<const Embeddings> embeddings,
                std::shared_ptr<const WordNet> wordnet, OfflineScorerConfig config = {});
  static absl::StatusOr<std::unique_ptr<OfflineScorer>> Load(const std::string& embeddings_path,
                                                             const std::string& wordnet_dir,
                                                             OfflineScorerConfig config = {});

  absl::string_view name() const override { return "offline"; }
  std::string model() const override { return "glove-6b-100d+wordnet-3.0"; }
  absl::StatusOr<ScoreResult> ScoreObjects(absl::string_view target,
                                           const std::vector<std::string>& labels,
                                           absl::Time deadline) override;
  absl::StatusOr<ScoreResult> ScoreObjectsInPlaces(
      absl::string_view target, const std::vector<std::string>& labels,
      const std::vector<std::vector<std::string>>& places, absl::Time deadline) override;
  absl::StatusOr<ScoreResult> ScoreRooms(absl::string_view target,
                                         const std::vector<std::string>& rooms,
                                         absl::Time deadline) override;
  absl::StatusOr<SimilarityResult> Similarity(absl::string_view target,
                                              const std::vector<std::string>& labels,
                                              absl::Time deadline) override;

  // Relatedness in about [-0.5, 1.5]; exposed for tests, the fake LLM and the evaluation report.
  double Relatedness(absl::string_view a, absl::string_view b) const;
  RelatednessParts Parts(absl::string_view a, absl::string_view b) const;
  // Cosine of the two labels' vectors.
  double EmbeddingSimilarity(absl::string_view a, absl::string_view b) const;
  // A label's vector (head noun and modifiers); empty when no word is known.
  std::vector<float> LabelVector(absl::string_view label) const;
  const std::shared_ptr<const WordNet>& wordnet() const { return wordnet_; }

 private:
  std::vector<uint32_t> LabelSenses(absl::string_view label) const;

  // What a label contributes to every comparison, computed once per label and kept.
  struct Features {
    std::vector<float> vector;
    std::vector<uint32_t> senses;                 // its first senses
    std::vector<WordNet::AncestorMap> ancestors;  // of its first senses
    std::vector<std::string> gloss;               // sorted stems: definition, synonyms, hypernyms
    std::vector<std::string> definition;          // sorted stems of its definitions alone
    std::vector<std::string> words;               // stems of the label's own words
    std::vector<uint32_t> wholes_and_parts;       // sorted: meronyms and holonyms of its senses
    std::vector<uint32_t> domains;                // sorted: the domains of its senses
  };
  std::shared_ptr<const Features> FeaturesOf(absl::string_view label) const;
  RelatednessParts Parts(const Features& a, const Features& b) const;
  absl::StatusOr<ScoreResult> Distribution(absl::string_view target,
                                           const std::vector<std::string>& labels,
                                           const std::vector<std::vector<int>>& places,
                                           absl::Time deadline) const;
  // Pair relatedness between n seen labels costs n²/2 comparisons (half a million at the request
  // limit of 1000 labels), yet the robot's memory changes far less often than the target does.
  // Empty when the correction is off.
  absl::StatusOr<std::shared_ptr<const std::vector<double>>> HubnessOf(
      const std::vector<std::string>& labels,
      const std::vector<std::shared_ptr<const Features>>& seen, absl::Time deadline) const;

  std::shared_ptr<const Embeddings> embeddings_;
  std::shared_ptr<const WordNet> wordnet_;
  OfflineScorerConfig config_;
  mutable std::mutex features_mu_;
  mutable absl::flat_hash_map<std::string, std::shared_ptr<const Features>> features_;
  mutable std::mutex hubness_mu_;
  // Keyed by the labels in request order; cleared whole when it reaches kHubnessCacheSize.
  mutable absl::flat_hash_map<std::string, std::shared_ptr<const std::vector<double>>> hubness_;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_OFFLINE_SCORER_H_
