#include "services/reasoning/core/label_text.h"

#include <algorithm>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "unicode/bytestream.h"
#include "unicode/normalizer2.h"
#include "unicode/stringpiece.h"

namespace losae::reasoning {

std::string CompatibilityNormalized(absl::string_view text) {
  // ASCII is its own NFKC form: most labels need no ICU call.
  if (std::all_of(text.begin(), text.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x80; }))
    return std::string(text);
  UErrorCode error = U_ZERO_ERROR;
  const icu::Normalizer2* nfkc = icu::Normalizer2::getNFKCInstance(error);
  if (U_FAILURE(error)) return std::string(text);
  std::string normalized;
  icu::StringByteSink<std::string> sink(&normalized);
  nfkc->normalizeUTF8(0, icu::StringPiece(text.data(), static_cast<int32_t>(text.size())), sink,
                      nullptr, error);
  return U_FAILURE(error) ? std::string(text) : normalized;
}

LabelWords SplitLabel(absl::string_view label_text) {
  const std::string label = CompatibilityNormalized(label_text);
  LabelWords out;
  std::string current;
  for (char c : label) {
    if (absl::ascii_isalnum(static_cast<unsigned char>(c))) {
      current.push_back(absl::ascii_tolower(static_cast<unsigned char>(c)));
    } else if (c == '\'') {
      continue;  // "worker's" → "workers"
    } else if (!current.empty()) {
      out.words.push_back(std::move(current));
      current.clear();
    }
  }
  if (!current.empty()) out.words.push_back(std::move(current));
  return out;
}

absl::Status ValidateLabel(absl::string_view label, absl::string_view field) {
  if (label.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ": empty label"));
  if (label.size() > kMaxLabelLength) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": label longer than ", kMaxLabelLength,
                                                   " characters (", label.size(), ")"));
  }
  for (size_t i = 0; i < label.size();) {
    const unsigned char c = static_cast<unsigned char>(label[i]);
    if (c < 0x20 || c == 0x7f) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": label contains a control character at byte ", i));
    }
    // UTF-8: the lead byte says how many continuation bytes follow.
    int extra = 0;
    if (c >= 0x80) {
      if ((c & 0xe0) == 0xc0) {
        extra = 1;
      } else if ((c & 0xf0) == 0xe0) {
        extra = 2;
      } else if ((c & 0xf8) == 0xf0) {
        extra = 3;
      } else {
        return absl::InvalidArgumentError(absl::StrCat(field, ": label is not valid UTF-8"));
      }
    }
    for (int k = 1; k <= extra; ++k) {
      const size_t at = i + static_cast<size_t>(k);
      if (at >= label.size() || (static_cast<unsigned char>(label[at]) & 0xc0) != 0x80) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": label is not valid UTF-8"));
      }
    }
    if (c == 0xc2 && i + 1 < label.size() &&
        static_cast<unsigned char>(label[i + 1]) < 0xa0) {  // C1 controls U+0080..U+009F
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": label contains a control character at byte ", i));
    }
    i += static_cast<size_t>(extra) + 1;
  }
  return absl::OkStatus();
}

absl::StatusOr<int> SuggestionCount(int requested) {
  if (requested < 0 || requested > 20) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_suggestions must be within 0..20, got ", requested));
  }
  return requested == 0 ? 3 : requested;
}

}  // namespace losae::reasoning
