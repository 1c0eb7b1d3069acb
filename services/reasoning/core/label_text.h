// How labels are read: lower-case words, the last one the head noun, the others its modifiers
// ("water hose nozzle" → head "nozzle", modifiers "water", "hose").
#ifndef LOSAE_SERVICES_REASONING_CORE_LABEL_TEXT_H_
#define LOSAE_SERVICES_REASONING_CORE_LABEL_TEXT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace losae::reasoning {

inline constexpr size_t kMaxLabelLength = 200;

struct LabelWords {
  std::vector<std::string> words;  // lower-case, letters and digits only
  std::string head() const { return words.empty() ? "" : words.back(); }
};

// Words of the label's compatibility form (NFKC), so that what a phone keyboard or a paste brings
// reads as typed: fullwidth "ＮＡＩＬＳ" is "nails", "ﬁle" is "file", a no-break space a space.
LabelWords SplitLabel(absl::string_view label);

// `text` in Unicode normalisation form KC (ICU); text that is not valid UTF-8 comes back as is.
std::string CompatibilityNormalized(absl::string_view text);

// A label must be non-empty, at most 200 bytes, valid UTF-8 and free of control characters.
absl::Status ValidateLabel(absl::string_view label, absl::string_view field);

// A request's max_suggestions: 0 means 3; INVALID_ARGUMENT outside 0..20. Both APIs that resolve
// labels (reasoning's ResolveLabel, the orchestrator's ResolveTarget) take it.
absl::StatusOr<int> SuggestionCount(int requested);

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_LABEL_TEXT_H_
