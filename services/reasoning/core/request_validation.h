// Checks shared by every reasoning RPC: a target, 1..1000 labels, each a valid label; duplicates
// are scored once.
#ifndef LOSAE_SERVICES_REASONING_CORE_REQUEST_VALIDATION_H_
#define LOSAE_SERVICES_REASONING_CORE_REQUEST_VALIDATION_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace losae::reasoning {

inline constexpr size_t kMaxLabelsPerRequest = 1000;

// Returns the distinct labels in first-seen order; `field` names the list in errors.
absl::StatusOr<std::vector<std::string>> ValidateQuery(absl::string_view target,
                                                       const std::vector<std::string>& labels,
                                                       absl::string_view field);

inline constexpr size_t kMaxPlacesPerRequest = 1000;

// Places (groups of labels) are bounded in number and size, and their labels valid.
absl::Status ValidatePlaces(const std::vector<std::vector<std::string>>& places);

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_REQUEST_VALIDATION_H_
