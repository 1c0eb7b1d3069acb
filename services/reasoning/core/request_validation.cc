#include "services/reasoning/core/request_validation.h"

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "services/reasoning/core/label_text.h"

namespace losae::reasoning {

absl::StatusOr<std::vector<std::string>> ValidateQuery(absl::string_view target,
                                                       const std::vector<std::string>& labels,
                                                       absl::string_view field) {
  if (absl::Status status = ValidateLabel(target, "target_label"); !status.ok()) return status;
  if (labels.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ": empty list"));
  if (labels.size() > kMaxLabelsPerRequest) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", labels.size(), " labels; at most ", kMaxLabelsPerRequest));
  }
  std::vector<std::string> distinct;
  absl::flat_hash_set<std::string> seen;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (absl::Status status = ValidateLabel(labels[i], absl::StrCat(field, "[", i, "]"));
        !status.ok()) {
      return status;
    }
    if (seen.insert(labels[i]).second) distinct.push_back(labels[i]);
  }
  return distinct;
}

absl::Status ValidatePlaces(const std::vector<std::vector<std::string>>& places) {
  if (places.size() > kMaxPlacesPerRequest) {
    return absl::InvalidArgumentError(
        absl::StrCat("places: ", places.size(), " places; at most ", kMaxPlacesPerRequest));
  }
  size_t total = 0;
  for (size_t p = 0; p < places.size(); ++p) {
    total += places[p].size();
    if (total > 10 * kMaxLabelsPerRequest) {
      return absl::InvalidArgumentError(absl::StrCat(
          "places: more than ", 10 * kMaxLabelsPerRequest, " labels in all places together"));
    }
    for (size_t i = 0; i < places[p].size(); ++i) {
      if (absl::Status status =
              ValidateLabel(places[p][i], absl::StrCat("places[", p, "].labels[", i, "]"));
          !status.ok()) {
        return status;
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace losae::reasoning
