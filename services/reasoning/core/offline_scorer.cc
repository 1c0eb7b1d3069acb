#include "services/reasoning/core/offline_scorer.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/reasoning/core/label_text.h"

namespace losae::reasoning {
namespace {

// Words that carry no meaning in a gloss.
const std::set<std::string>& StopWords() {
  static const auto* words = new std::set<std::string>{
      "a", "an", "the", "of", "and", "or", "for", "to", "in", "on", "with", "by", "at", "from",
      "as", "is", "are", "be", "that", "which", "it", "its", "used", "use", "using", "into", "one",
      "something", "someone", "any", "other", "such", "etc", "e", "g", "usually", "often",
      "especially", "small", "large", "kind", "type", "form", "part", "having", "has", "made"};
  return *words;
}

std::string Stem(std::string word) {
  if (word.size() > 4 && word.compare(word.size() - 3, 3, "ing") == 0) word.resize(word.size() - 3);
  if (word.size() > 3 && word.back() == 's') word.pop_back();
  return word;
}

}  // namespace

absl::Status OfflineScorerConfig::Validate() const {
  for (double w : {embedding_weight, taxonomy_weight, gloss_weight, head_weight}) {
    if (!std::isfinite(w) || w < 0) return absl::InvalidArgumentError("weights must be >= 0");
  }
  if (head_weight > 1) return absl::InvalidArgumentError("head_weight must be <= 1");
  if (!(temperature > 0)) return absl::InvalidArgumentError("temperature must be > 0");
  return absl::OkStatus();
}

OfflineScorer::OfflineScorer(std::shared_ptr<const Embeddings> embeddings,
                             std::shared_ptr<const WordNet> wordnet, OfflineScorerConfig config)
    : embeddings_(std::move(embeddings)), wordnet_(std::move(wordnet)), config_(config) {}

absl::StatusOr<std::unique_ptr<OfflineScorer>> OfflineScorer::Load(
    const std::string& embeddings_path, const std::string& wordnet_dir,
    OfflineScorerConfig config) {
  if (absl::Status status = config.Validate(); !status.ok()) return status;
  absl::StatusOr<std::unique_ptr<Embeddings>> embeddings = Embeddings::Open(embeddings_path);
  if (!embeddings.ok()) return embeddings.status();
  absl::StatusOr<std::unique_ptr<WordNet>> wordnet = WordNet::Open(wordnet_dir);
  if (!wordnet.ok()) return wordnet.status();
  return std::make_unique<OfflineScorer>(std::shared_ptr<const Embeddings>(*std::move(embeddings)),
                                         std::shared_ptr<const WordNet>(*std::move(wordnet)),
                                         config);
}

std::vector<float> OfflineScorer::LabelVector(absl::string_view label) const {
  if (embeddings_ == nullptr) return {};
  const LabelWords words = SplitLabel(label);
  if (words.words.empty()) return {};
  std::vector<float> head;
  std::vector<float> modifiers;
  int modifier_count = 0;
  for (size_t i = 0; i < words.words.size(); ++i) {
    std::optional<std::vector<float>> v = embeddings_->Vector(words.words[i]);
    if (!v.has_value()) continue;
    if (i + 1 == words.words.size()) {
      head = *v;
    } else {
      if (modifiers.empty()) modifiers.assign(v->size(), 0.0f);
      for (size_t k = 0; k < v->size(); ++k) modifiers[k] += (*v)[k];
      ++modifier_count;
    }
  }
  if (head.empty() && modifiers.empty()) return {};
  const size_t dim = head.empty() ? modifiers.size() : head.size();
  std::vector<float> out(dim, 0.0f);
  // Without a known head, the modifiers stand for the whole label (and vice versa).
  const double head_share = modifiers.empty() ? 1.0 : head.empty() ? 0.0 : config_.head_weight;
  for (size_t k = 0; k < dim; ++k) {
    double value = 0;
    if (!head.empty()) value += head_share * head[k];
    if (modifier_count > 0) value += (1 - head_share) * modifiers[k] / modifier_count;
    out[k] = static_cast<float>(value);
  }
  return out;
}

std::vector<uint32_t> OfflineScorer::LabelSenses(absl::string_view label) const {
  if (wordnet_ == nullptr) return {};
  const LabelWords words = SplitLabel(label);
  if (words.words.empty()) return {};
  // The whole label as a WordNet compound first ("water_tap", "bolt_cutter"), else its head noun.
  std::vector<uint32_t> senses = wordnet_->Senses(absl::StrJoin(words.words, "_"));
  if (senses.empty() && words.words.size() > 2) {
    std::vector<std::string> tail(words.words.end() - 2, words.words.end());
    senses = wordnet_->Senses(absl::StrJoin(tail, "_"));
  }
  if (senses.empty()) senses = wordnet_->Senses(words.head());
  return senses;
}

std::vector<std::string> OfflineScorer::GlossWords(const std::vector<uint32_t>& senses) const {
  std::vector<std::string> out;
  if (senses.empty()) return out;
  const Synset synset = wordnet_->Read(senses.front());
  std::string text = synset.gloss;
  for (uint32_t parent : synset.hypernyms) {
    const Synset hypernym = wordnet_->Read(parent);
    absl::StrAppend(&text, " ", absl::StrJoin(hypernym.words, " "));
  }
  for (const std::string& w : synset.words) absl::StrAppend(&text, " ", w);
  for (const std::string& word : SplitLabel(text).words) {
    if (StopWords().count(word) == 0 && word.size() > 2) out.push_back(Stem(word));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::shared_ptr<const OfflineScorer::Features> OfflineScorer::FeaturesOf(
    absl::string_view label) const {
  {
    std::lock_guard<std::mutex> lock(features_mu_);
    auto it = features_.find(label);
    if (it != features_.end()) return it->second;
  }
  auto features = std::make_shared<Features>();
  features->vector = LabelVector(label);
  if (wordnet_ != nullptr) {
    const std::vector<uint32_t> senses = LabelSenses(label);
    for (size_t i = 0; i < std::min<size_t>(senses.size(), 3); ++i) {
      features->ancestors.push_back(wordnet_->Ancestors(senses[i]));
    }
    features->gloss = GlossWords(senses);
  }
  std::lock_guard<std::mutex> lock(features_mu_);
  // Bounded: labels come from requests, and a farm has far fewer than this.
  if (features_.size() >= 50000) features_.clear();
  features_.emplace(std::string(label), features);
  return features;
}

double OfflineScorer::EmbeddingSimilarity(absl::string_view a, absl::string_view b) const {
  return Cosine(FeaturesOf(a)->vector, FeaturesOf(b)->vector);
}

double OfflineScorer::Relatedness(absl::string_view a, absl::string_view b) const {
  return Relatedness(*FeaturesOf(a), *FeaturesOf(b));
}

double OfflineScorer::Relatedness(const Features& a, const Features& b) const {
  double score = config_.embedding_weight * Cosine(a.vector, b.vector);
  if (wordnet_ != nullptr) {
    score += config_.taxonomy_weight * wordnet_->WuPalmer(a.ancestors, b.ancestors);
    if (!a.gloss.empty() && !b.gloss.empty()) {
      std::vector<std::string> shared;
      std::set_intersection(a.gloss.begin(), a.gloss.end(), b.gloss.begin(), b.gloss.end(),
                            std::back_inserter(shared));
      score += config_.gloss_weight * static_cast<double>(shared.size()) /
               std::sqrt(static_cast<double>(a.gloss.size() * b.gloss.size()));
    }
  }
  return score;
}

absl::StatusOr<ScoreResult> OfflineScorer::Distribution(absl::string_view target,
                                                        const std::vector<std::string>& labels) const {
  ScoreResult result;
  result.backend = std::string(name());
  result.model = model();
  const std::shared_ptr<const Features> target_features = FeaturesOf(target);
  std::vector<std::shared_ptr<const Features>> seen;
  for (const std::string& label : labels) seen.push_back(FeaturesOf(label));
  std::vector<double> hubness(labels.size(), 0.0);
  if (config_.hubness_weight > 0 && labels.size() > 1) {
    std::vector<std::vector<double>> r(labels.size(), std::vector<double>(labels.size(), 0.0));
    for (size_t i = 0; i < labels.size(); ++i) {
      for (size_t j = i + 1; j < labels.size(); ++j) {
        r[i][j] = r[j][i] = Relatedness(*seen[i], *seen[j]);
      }
    }
    const size_t k = std::min<size_t>(static_cast<size_t>(std::max(1, config_.hubness_neighbours)),
                                      labels.size() - 1);
    for (size_t i = 0; i < labels.size(); ++i) {
      std::vector<double> others;
      for (size_t j = 0; j < labels.size(); ++j) {
        if (j != i) others.push_back(r[i][j]);
      }
      std::partial_sort(others.begin(), others.begin() + static_cast<long>(k), others.end(),
                        std::greater<double>());
      double sum = 0;
      for (size_t m = 0; m < k; ++m) sum += others[m];
      hubness[i] = sum / static_cast<double>(k);
    }
  }
  for (size_t i = 0; i < labels.size(); ++i) {
    LabelScore score;
    score.label = labels[i];
    const double relatedness = Relatedness(*target_features, *seen[i]) -
                               config_.hubness_weight * hubness[i];
    score.mean_logprob = relatedness / config_.temperature;
    score.answer = labels[i];
    result.scores.push_back(std::move(score));
  }
  if (absl::Status status = NormalizeScores(result.scores); !status.ok()) return status;
  return result;
}

absl::StatusOr<ScoreResult> OfflineScorer::ScoreObjects(absl::string_view target,
                                                        const std::vector<std::string>& labels,
                                                        absl::Time) {
  return Distribution(target, labels);
}

absl::StatusOr<ScoreResult> OfflineScorer::ScoreRooms(absl::string_view target,
                                                      const std::vector<std::string>& rooms,
                                                      absl::Time) {
  return Distribution(target, rooms);
}

absl::StatusOr<SimilarityResult> OfflineScorer::Similarity(absl::string_view target,
                                                           const std::vector<std::string>& labels,
                                                           absl::Time) {
  SimilarityResult result;
  result.backend = std::string(name());
  result.model = "glove-6b-100d";
  for (const std::string& label : labels) {
    result.similarities.push_back({label, EmbeddingSimilarity(target, label)});
  }
  return result;
}

}  // namespace losae::reasoning
