#include "services/reasoning/core/offline_scorer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/reasoning/core/label_text.h"

namespace losae::reasoning {
namespace {

// Distinct robot memories whose hubness penalties are kept (a stack serves one or two robots).
constexpr size_t kHubnessCacheSize = 16;

// Words that carry no meaning in a gloss.
const std::set<std::string>& StopWords() {
  static const auto* words = new std::set<std::string>{
      "a",     "an",   "the",  "of",        "and",     "or",         "for",   "to",
      "in",    "on",   "with", "by",        "at",      "from",       "as",    "is",
      "are",   "be",   "that", "which",     "it",      "its",        "used",  "use",
      "using", "into", "one",  "something", "someone", "any",        "other", "such",
      "etc",   "e",    "g",    "usually",   "often",   "especially", "small", "large",
      "kind",  "type", "form", "part",      "having",  "has",        "made"};
  return *words;
}

// A crude stem, enough to match a definition's "hammered" with "hammer", "boxes" with "box" and
// "tires" with "tire": plural -s (-es after x, ch, sh), then -ing or -ed, then a final -e after at
// least four letters (so that "tape" does not become "tap" nor "cane" "can").
std::string Stem(std::string word) {
  auto strip = [&word](absl::string_view suffix, size_t keep) {
    if (word.size() >= suffix.size() + keep &&
        absl::string_view(word).substr(word.size() - suffix.size()) == suffix) {
      word.resize(word.size() - suffix.size());
      return true;
    }
    return false;
  };
  const auto ends_with = [&word](absl::string_view suffix) {
    return absl::EndsWith(word, suffix) && word.size() > suffix.size() + 1;
  };
  if (ends_with("xes") || ends_with("ches") || ends_with("shes")) {
    strip("es", 2);
  } else if (!strip("ss", 1)) {
    strip("s", 3);
  }
  if (!strip("ing", 3)) strip("ed", 3);
  strip("e", 4);
  return word;
}

// 1 for the same stem, 0.8 when one stem (of at least 4 letters) begins the other ("chain" and
// "chainsaw", "stapl" and "stapler").
double StemMatch(const std::string& a, const std::string& b) {
  if (a == b) return 1;
  const std::string& shorter = a.size() < b.size() ? a : b;
  const std::string& longer = a.size() < b.size() ? b : a;
  if (shorter.size() >= 4 && longer.compare(0, shorter.size(), shorter) == 0) return 0.8;
  return 0;
}

// The share of `words` found in `in` (each word's best match).
double MatchedShare(const std::vector<std::string>& words, const std::vector<std::string>& in) {
  if (words.empty() || in.empty()) return 0;
  double sum = 0;
  for (const std::string& w : words) {
    double best = 0;
    for (const std::string& v : in) best = std::max(best, StemMatch(w, v));
    sum += best;
  }
  return sum / static_cast<double>(words.size());
}

// As MatchedShare between two labels' words, except that the last (head) word of one is not
// matched with the last of the other: that match is `same_head`'s evidence.
double SharedWordsButHeads(const std::vector<std::string>& words,
                           const std::vector<std::string>& in) {
  if (words.empty() || in.empty()) return 0;
  double sum = 0;
  for (size_t i = 0; i < words.size(); ++i) {
    double best = 0;
    for (size_t j = 0; j < in.size(); ++j) {
      if (i + 1 == words.size() && j + 1 == in.size()) continue;
      best = std::max(best, StemMatch(words[i], in[j]));
    }
    sum += best;
  }
  return sum / static_cast<double>(words.size());
}

std::vector<std::string> ContentStems(absl::string_view text) {
  std::vector<std::string> out;
  for (const std::string& word : SplitLabel(text).words) {
    if (StopWords().count(word) == 0 && word.size() > 2) out.push_back(Stem(word));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool SharesAny(const std::vector<uint32_t>& sorted, const std::vector<uint32_t>& values) {
  for (uint32_t v : values) {
    if (std::binary_search(sorted.begin(), sorted.end(), v)) return true;
  }
  return false;
}

}  // namespace

absl::Status OfflineScorerConfig::Validate() const {
  for (double w :
       {embedding_weight, taxonomy_weight, gloss_weight, lexical_weight, same_head_weight,
        definition_weight, part_weight, domain_weight, place_weight, head_weight, hubness_weight}) {
    if (!std::isfinite(w) || w < 0) return absl::InvalidArgumentError("weights must be >= 0");
  }
  if (head_weight > 1) return absl::InvalidArgumentError("head_weight must be <= 1");
  if (!(temperature > 0)) return absl::InvalidArgumentError("temperature must be > 0");
  if (hubness_neighbours < 1) return absl::InvalidArgumentError("hubness_neighbours must be >= 1");
  if (!(uniform_mix >= 0 && uniform_mix < 1)) {
    return absl::InvalidArgumentError("uniform_mix must be within [0, 1)");
  }
  return absl::OkStatus();
}

double CombineParts(const RelatednessParts& parts, const OfflineScorerConfig& config) {
  return config.embedding_weight * parts.embedding + config.taxonomy_weight * parts.taxonomy +
         config.gloss_weight * parts.gloss + config.lexical_weight * parts.lexical +
         config.same_head_weight * parts.same_head +
         config.definition_weight * parts.definition + config.part_weight * parts.part +
         config.domain_weight * parts.domain;
}

std::vector<double> HubnessPenalties(const std::vector<std::vector<double>>& related, int k) {
  const size_t n = related.size();
  std::vector<double> penalty(n, 0.0);
  if (n < 2 || k <= 0) return penalty;
  const size_t neighbours = std::min<size_t>(static_cast<size_t>(k), n - 1);
  std::vector<double> others;
  for (size_t i = 0; i < n; ++i) {
    others.clear();
    for (size_t j = 0; j < n; ++j) {
      if (j != i) others.push_back(related[i][j]);
    }
    std::partial_sort(others.begin(), others.begin() + static_cast<long>(neighbours),
                      others.end(), std::greater<double>());
    double sum = 0;
    for (size_t m = 0; m < neighbours; ++m) sum += others[m];
    penalty[i] = sum / static_cast<double>(neighbours);
  }
  return penalty;
}

std::vector<double> CombinedScores(const std::vector<RelatednessParts>& to_target,
                                   const std::vector<std::vector<RelatednessParts>>& between,
                                   const std::vector<std::vector<int>>& places,
                                   const OfflineScorerConfig& config) {
  std::vector<double> penalty;
  if (config.hubness_weight > 0) {
    std::vector<std::vector<double>> related(between.size());
    for (size_t i = 0; i < between.size(); ++i) {
      related[i].reserve(between[i].size());
      for (const RelatednessParts& parts : between[i]) {
        related[i].push_back(CombineParts(parts, config));
      }
    }
    penalty = HubnessPenalties(related, config.hubness_neighbours);
  }
  return CombinedScores(to_target, penalty, places, config);
}

std::vector<double> CombinedScores(const std::vector<RelatednessParts>& to_target,
                                   const std::vector<double>& hubness_penalty,
                                   const std::vector<std::vector<int>>& places,
                                   const OfflineScorerConfig& config) {
  const size_t n = to_target.size();
  std::vector<double> score(n);
  for (size_t i = 0; i < n; ++i) score[i] = CombineParts(to_target[i], config);
  if (config.hubness_weight > 0 && hubness_penalty.size() == n) {
    for (size_t i = 0; i < n; ++i) score[i] -= config.hubness_weight * hubness_penalty[i];
  }
  if (config.place_weight > 0) {
    // Each label's own score stands for its place when it was remembered alone.
    std::vector<double> best_place = score;
    for (const std::vector<int>& place : places) {
      double best = -1e300;
      for (int i : place) best = std::max(best, score[static_cast<size_t>(i)]);
      for (int i : place) {
        best_place[static_cast<size_t>(i)] = std::max(best_place[static_cast<size_t>(i)], best);
      }
    }
    for (size_t i = 0; i < n; ++i) score[i] += config.place_weight * best_place[i];
  }
  for (double& s : score) s /= config.temperature;
  return score;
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

std::shared_ptr<const OfflineScorer::Features> OfflineScorer::FeaturesOf(
    absl::string_view label) const {
  {
    std::lock_guard<std::mutex> lock(features_mu_);
    auto it = features_.find(label);
    if (it != features_.end()) return it->second;
  }
  auto features = std::make_shared<Features>();
  features->vector = LabelVector(label);
  for (const std::string& word : SplitLabel(label).words) features->words.push_back(Stem(word));
  if (wordnet_ != nullptr) {
    const std::vector<uint32_t> senses = LabelSenses(label);
    std::string gloss_text, definition_text;
    for (size_t i = 0; i < std::min<size_t>(senses.size(), 3); ++i) {
      features->senses.push_back(senses[i]);
      features->ancestors.push_back(wordnet_->Ancestors(senses[i]));
      const Synset synset = wordnet_->Read(senses[i]);
      features->wholes_and_parts.insert(features->wholes_and_parts.end(), synset.related.begin(),
                                        synset.related.end());
      features->domains.insert(features->domains.end(), synset.domains.begin(),
                               synset.domains.end());
      // The most frequent senses' definitions; the gloss feature keeps to the first, as before.
      if (i < 2) absl::StrAppend(&definition_text, " ", synset.gloss);
      if (i == 0) {
        gloss_text = synset.gloss;
        for (uint32_t parent : synset.hypernyms) {
          absl::StrAppend(&gloss_text, " ", absl::StrJoin(wordnet_->Read(parent).words, " "));
        }
        absl::StrAppend(&gloss_text, " ", absl::StrJoin(synset.words, " "));
      }
    }
    features->gloss = ContentStems(gloss_text);
    features->definition = ContentStems(definition_text);
    std::sort(features->wholes_and_parts.begin(), features->wholes_and_parts.end());
    std::sort(features->domains.begin(), features->domains.end());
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
  return CombineParts(Parts(a, b), config_);
}

RelatednessParts OfflineScorer::Parts(absl::string_view a, absl::string_view b) const {
  return Parts(*FeaturesOf(a), *FeaturesOf(b));
}

RelatednessParts OfflineScorer::Parts(const Features& a, const Features& b) const {
  RelatednessParts parts;
  parts.embedding = Cosine(a.vector, b.vector);
  parts.lexical =
      std::max(SharedWordsButHeads(a.words, b.words), SharedWordsButHeads(b.words, a.words));
  if (!a.words.empty() && !b.words.empty()) {
    // Scaled as the share it would have been: one word of the shorter label's.
    parts.same_head = StemMatch(a.words.back(), b.words.back()) /
                      static_cast<double>(std::min(a.words.size(), b.words.size()));
  }
  if (wordnet_ == nullptr) return parts;
  parts.taxonomy = wordnet_->WuPalmer(a.ancestors, b.ancestors);
  if (!a.gloss.empty() && !b.gloss.empty()) {
    std::vector<std::string> shared;
    std::set_intersection(a.gloss.begin(), a.gloss.end(), b.gloss.begin(), b.gloss.end(),
                          std::back_inserter(shared));
    parts.gloss = static_cast<double>(shared.size()) /
                  std::sqrt(static_cast<double>(a.gloss.size() * b.gloss.size()));
  }
  parts.definition =
      std::max(MatchedShare(b.words, a.definition), MatchedShare(a.words, b.definition));
  if (SharesAny(a.wholes_and_parts, b.senses) || SharesAny(b.wholes_and_parts, a.senses)) {
    parts.part = 1;
  } else if (SharesAny(a.wholes_and_parts, b.wholes_and_parts)) {
    parts.part = 0.5;
  }
  if (SharesAny(a.domains, b.domains) || SharesAny(a.domains, b.senses) ||
      SharesAny(b.domains, a.senses)) {
    parts.domain = 1;
  }
  return parts;
}

absl::StatusOr<std::shared_ptr<const std::vector<double>>> OfflineScorer::HubnessOf(
    const std::vector<std::string>& labels,
    const std::vector<std::shared_ptr<const Features>>& seen, absl::Time deadline) const {
  if (config_.hubness_weight <= 0) return std::make_shared<const std::vector<double>>();
  const std::string key = absl::StrJoin(labels, "\n");
  {
    std::lock_guard<std::mutex> lock(hubness_mu_);
    auto it = hubness_.find(key);
    if (it != hubness_.end()) return it->second;
  }
  const size_t n = seen.size();
  std::vector<std::vector<double>> related(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i) {
    // One clock read per row: the whole matrix of 1000 labels takes about half a second.
    if (absl::Now() > deadline) {
      return absl::DeadlineExceededError(
          absl::StrCat("offline scorer: relating ", n, " seen labels to each other outlasted the "
                       "request's deadline (row ", i, " of ", n, ")"));
    }
    for (size_t j = i + 1; j < n; ++j) {
      related[i][j] = related[j][i] = CombineParts(Parts(*seen[i], *seen[j]), config_);
    }
  }
  auto penalty = std::make_shared<const std::vector<double>>(
      HubnessPenalties(related, config_.hubness_neighbours));
  std::lock_guard<std::mutex> lock(hubness_mu_);
  if (hubness_.size() >= kHubnessCacheSize) hubness_.clear();
  hubness_.emplace(key, penalty);
  return penalty;
}

absl::StatusOr<ScoreResult> OfflineScorer::Distribution(
    absl::string_view target, const std::vector<std::string>& labels,
    const std::vector<std::vector<int>>& places, absl::Time deadline) const {
  ScoreResult result;
  result.backend = std::string(name());
  result.model = model();
  const std::shared_ptr<const Features> target_features = FeaturesOf(target);
  std::vector<std::shared_ptr<const Features>> seen;
  for (const std::string& label : labels) seen.push_back(FeaturesOf(label));
  const size_t n = labels.size();
  std::vector<RelatednessParts> to_target(n);
  for (size_t i = 0; i < n; ++i) to_target[i] = Parts(*target_features, *seen[i]);
  const absl::StatusOr<std::shared_ptr<const std::vector<double>>> hubness =
      HubnessOf(labels, seen, deadline);
  if (!hubness.ok()) return hubness.status();
  const std::vector<double> scores = CombinedScores(to_target, **hubness, places, config_);
  for (size_t i = 0; i < n; ++i) {
    LabelScore score;
    score.label = labels[i];
    score.mean_logprob = scores[i];
    score.answer = labels[i];
    result.scores.push_back(std::move(score));
  }
  if (absl::Status status = NormalizeScores(result.scores); !status.ok()) return status;
  if (config_.uniform_mix > 0) {
    for (LabelScore& s : result.scores) {
      s.probability =
          (1 - config_.uniform_mix) * s.probability + config_.uniform_mix / static_cast<double>(n);
    }
  }
  return result;
}

absl::StatusOr<ScoreResult> OfflineScorer::ScoreObjects(absl::string_view target,
                                                        const std::vector<std::string>& labels,
                                                        absl::Time deadline) {
  return Distribution(target, labels, {}, deadline);
}

absl::StatusOr<ScoreResult> OfflineScorer::ScoreObjectsInPlaces(
    absl::string_view target, const std::vector<std::string>& labels,
    const std::vector<std::vector<std::string>>& places, absl::Time deadline) {
  absl::flat_hash_map<absl::string_view, int> index;
  for (size_t i = 0; i < labels.size(); ++i) index.emplace(labels[i], static_cast<int>(i));
  std::vector<std::vector<int>> groups;
  for (const std::vector<std::string>& place : places) {
    std::vector<int> group;
    for (const std::string& label : place) {
      auto it = index.find(label);
      // A place may name labels the request does not ask about; they carry no score.
      if (it != index.end()) group.push_back(it->second);
    }
    if (group.size() > 1) groups.push_back(std::move(group));
  }
  return Distribution(target, labels, groups, deadline);
}

absl::StatusOr<ScoreResult> OfflineScorer::ScoreRooms(absl::string_view target,
                                                      const std::vector<std::string>& rooms,
                                                      absl::Time deadline) {
  return Distribution(target, rooms, {}, deadline);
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
