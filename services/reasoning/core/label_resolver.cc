#include "services/reasoning/core/label_resolver.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/reasoning/core/label_text.h"
#include "services/reasoning/core/request_validation.h"

namespace losae::reasoning {
namespace {

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

absl::string_view LabelMatchName(LabelMatch match) {
  switch (match) {
    case LabelMatch::kExact:
      return "exact";
    case LabelMatch::kNormalized:
      return "normalized";
    case LabelMatch::kSynonym:
      return "synonym";
    case LabelMatch::kNone:
      break;
  }
  return "none";
}

LabelResolver::LabelResolver(std::shared_ptr<const WordNet> wordnet,
                             std::shared_ptr<const OfflineScorer> scorer)
    : wordnet_(std::move(wordnet)), scorer_(std::move(scorer)) {}

std::string LabelResolver::Canonical(absl::string_view label) const {
  LabelWords words = SplitLabel(label);
  if (!words.words.empty() && wordnet_ != nullptr) {
    words.words.back() = wordnet_->BaseForm(words.words.back());
  }
  return absl::StrJoin(words.words, "");
}

std::vector<uint32_t> LabelResolver::SynonymSenses(absl::string_view label) const {
  if (wordnet_ == nullptr) return {};
  const LabelWords words = SplitLabel(label);
  if (words.words.empty()) return {};
  // The whole label as one lemma ("pitch_fork", "spanner"); a head noun alone is not a synonym.
  std::vector<uint32_t> senses = wordnet_->Senses(absl::StrJoin(words.words, "_"));
  if (senses.empty() && words.words.size() > 1) {
    senses = wordnet_->Senses(absl::StrJoin(words.words, ""));
  }
  return senses;
}

absl::StatusOr<LabelResolution> LabelResolver::Resolve(absl::string_view text,
                                                       const std::vector<std::string>& known,
                                                       size_t max_suggestions) const {
  if (absl::Status status = ValidateLabel(text, "text"); !status.ok()) return status;
  absl::StatusOr<std::vector<std::string>> labels = ValidateQuery(text, known, "known_labels");
  if (!labels.ok()) return labels.status();
  LabelResolution resolution;
  const std::string canonical = Canonical(text);
  if (canonical.empty()) {
    return absl::InvalidArgumentError("text: no letters or digits");
  }
  for (const std::string& label : *labels) {
    if (label == text) {
      resolution = {label, LabelMatch::kExact, {}};
      break;
    }
    if (resolution.match == LabelMatch::kNone && Canonical(label) == canonical) {
      resolution = {label, LabelMatch::kNormalized, {}};
    }
  }
  if (resolution.match == LabelMatch::kNone) {
    // The known label sharing the text's most frequent sense wins.
    const std::vector<uint32_t> wanted = SynonymSenses(text);
    size_t best_sense = wanted.size();
    for (const std::string& label : *labels) {
      for (uint32_t sense : SynonymSenses(label)) {
        const size_t at =
            static_cast<size_t>(std::find(wanted.begin(), wanted.end(), sense) - wanted.begin());
        if (at < best_sense) {
          best_sense = at;
          resolution = {label, LabelMatch::kSynonym, {}};
        }
      }
    }
  }
  struct Candidate {
    bool begins;
    double score;
    const std::string* label;
  };
  const std::string typed = absl::StrJoin(SplitLabel(text).words, "");
  std::vector<Candidate> candidates;
  for (const std::string& label : *labels) {
    if (label == resolution.resolved) continue;
    const std::string other = absl::StrJoin(SplitLabel(label).words, "");
    const bool begins = other.compare(0, typed.size(), typed) == 0;
    const double spelling = 1.0 - static_cast<double>(EditDistance(canonical, other)) /
                                      static_cast<double>(std::max(canonical.size(), other.size()));
    const double related = scorer_ != nullptr ? scorer_->Relatedness(text, label) : 0.0;
    candidates.push_back({begins, related + spelling, &label});
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.begins != b.begins) return a.begins;
    if (a.score != b.score) return a.score > b.score;
    return *a.label < *b.label;
  });
  for (size_t i = 0; i < std::min(max_suggestions, candidates.size()); ++i) {
    resolution.suggestions.push_back(*candidates[i].label);
  }
  return resolution;
}

}  // namespace losae::reasoning
