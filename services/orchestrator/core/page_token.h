// Opaque page tokens (Google's AIP-158): where the last page ended, bound to the filters it was
// asked with, so a token cannot be replayed against another query.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_PAGE_TOKEN_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_PAGE_TOKEN_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace losae::orchestrator {

struct PagePosition {
  // Episodes, newest first: the last one returned.
  double started = 0;
  std::string id;
  // Objects, in id order: the last one returned.
  int64_t object_id = 0;
};

// A fingerprint of a query's filters (everything but the page size and token).
std::string FilterFingerprint(absl::string_view filters);

std::string EncodePageToken(const PagePosition& position, absl::string_view fingerprint);

// INVALID_ARGUMENT for a token that is malformed or was issued for other filters.
absl::StatusOr<PagePosition> DecodePageToken(absl::string_view token,
                                             absl::string_view fingerprint);

// page_size as AIP-158 has it: negative is INVALID_ARGUMENT, 0 is `fallback`, above 1000 is 1000.
absl::StatusOr<int> PageSize(int requested, int fallback);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_PAGE_TOKEN_H_
