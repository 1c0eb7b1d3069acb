// Which of the detector's labels a worker means: "Nails " is "nails", "spanner" is "wrench",
// "pitch fork" is "pitchfork"; "unobtainium" is none of them, with the nearest known labels
// offered instead. Deterministic and local (WordNet and the offline scorer), so it answers before
// the robot moves and as the worker types.
#ifndef LOSAE_SERVICES_REASONING_CORE_LABEL_RESOLVER_H_
#define LOSAE_SERVICES_REASONING_CORE_LABEL_RESOLVER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/reasoning/core/label_text.h"
#include "services/reasoning/core/offline_scorer.h"
#include "services/reasoning/core/wordnet.h"

namespace losae::reasoning {

enum class LabelMatch {
  kNone,
  kExact,
  kNormalized,  // case, white space, punctuation, plural, or words run together
  kSynonym,     // a WordNet synonym of a known label
};

absl::string_view LabelMatchName(LabelMatch match);

struct LabelResolution {
  std::string resolved;  // a known label; empty when kNone
  LabelMatch match = LabelMatch::kNone;
  // Known labels nearest to the text, best first: those it begins first (as a worker types), then
  // by relatedness and spelling. Never the resolved label itself.
  std::vector<std::string> suggestions;
};

class LabelResolver {
 public:
  // `scorer` may be null: suggestions then rank by spelling alone.
  LabelResolver(std::shared_ptr<const WordNet> wordnet,
                std::shared_ptr<const OfflineScorer> scorer);

  // INVALID_ARGUMENT for an invalid text or known label, or no known labels.
  absl::StatusOr<LabelResolution> Resolve(absl::string_view text,
                                          const std::vector<std::string>& known,
                                          size_t max_suggestions = 3) const;

 private:
  // Lower-case words, the last in its WordNet base form, run together: what the text means
  // regardless of case, spacing and number.
  std::string Canonical(absl::string_view label) const;
  std::vector<uint32_t> SynonymSenses(absl::string_view label) const;

  std::shared_ptr<const WordNet> wordnet_;
  std::shared_ptr<const OfflineScorer> scorer_;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_LABEL_RESOLVER_H_
