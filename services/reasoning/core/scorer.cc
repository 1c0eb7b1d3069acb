#include "services/reasoning/core/scorer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"

namespace losae::reasoning {

absl::Status NormalizeScores(std::vector<LabelScore>& scores) {
  double max_logprob = -std::numeric_limits<double>::infinity();
  std::string first_error;
  for (const LabelScore& s : scores) {
    if (s.error.empty()) {
      max_logprob = std::max(max_logprob, s.mean_logprob);
    } else if (first_error.empty()) {
      first_error = absl::StrCat(s.label, ": ", s.error);
    }
  }
  if (!std::isfinite(max_logprob)) {
    for (LabelScore& s : scores) s.probability = 0;
    return absl::UnavailableError(absl::StrCat("no label could be scored (", first_error, ")"));
  }
  double total = 0;
  for (LabelScore& s : scores) {
    s.probability = s.error.empty() ? std::exp(s.mean_logprob - max_logprob) : 0.0;
    total += s.probability;
  }
  for (LabelScore& s : scores) s.probability /= total;
  return absl::OkStatus();
}

}  // namespace losae::reasoning
