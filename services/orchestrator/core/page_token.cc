#include "services/orchestrator/core/page_token.h"

#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/hashing/fnv1a.h"

namespace losae::orchestrator {
namespace {

constexpr char kVersion[] = "p1";

absl::Status BadToken() {
  return absl::InvalidArgumentError(
      "page_token: not a token this server issued for these filters (ask again without it)");
}

}  // namespace

std::string FilterFingerprint(absl::string_view filters) {
  return absl::StrFormat("%016x", hashing::Fnv1a(filters));
}

std::string EncodePageToken(const PagePosition& position, absl::string_view fingerprint) {
  return absl::WebSafeBase64Escape(absl::StrCat(kVersion, "|", fingerprint, "|",
                                                absl::StrFormat("%.17g", position.started), "|",
                                                position.object_id, "|", position.id));
}

absl::StatusOr<PagePosition> DecodePageToken(absl::string_view token,
                                             absl::string_view fingerprint) {
  std::string text;
  if (token.size() > 1024 || !absl::WebSafeBase64Unescape(token, &text)) return BadToken();
  // The id comes last and may itself hold '|'.
  std::vector<absl::string_view> parts = absl::StrSplit(text, absl::MaxSplits('|', 4));
  if (parts.size() != 5 || parts[0] != kVersion || parts[1] != fingerprint) return BadToken();
  PagePosition position;
  if (!absl::SimpleAtod(parts[2], &position.started) ||
      !absl::SimpleAtoi(parts[3], &position.object_id)) {
    return BadToken();
  }
  position.id = std::string(parts[4]);
  return position;
}

absl::StatusOr<int> PageSize(int requested, int fallback) {
  if (requested < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("page_size must not be negative, got ", requested));
  }
  if (requested == 0) return fallback;
  return std::min(requested, 1000);
}

}  // namespace losae::orchestrator
