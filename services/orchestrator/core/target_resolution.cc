#include "services/orchestrator/core/target_resolution.h"

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/runtime/grpc_status.h"

namespace losae::orchestrator {

absl::StatusOr<v1::ListLabelsResponse> TargetResolver::Labels() {
  absl::StatusOr<v1::ListLabelsResponse> labels = perception_->ListLabels();
  std::lock_guard<std::mutex> lock(mu_);
  if (labels.ok()) {
    last_labels_ = *labels;
    return labels;
  }
  if (last_labels_.has_value()) return *last_labels_;
  return absl::UnavailableError(absl::StrCat(
      "cannot check the target against the detector's labels: ", labels.status().message()));
}

absl::StatusOr<v1::ResolveTargetResponse> TargetResolver::Resolve(absl::string_view text,
                                                                  int max_suggestions) {
  absl::StatusOr<v1::ListLabelsResponse> labels = Labels();
  if (!labels.ok()) return labels.status();
  v1::ResolveTargetResponse out;
  out.set_detector(labels->detector());
  if (labels->labels().empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the detector (", labels->detector(), ") knows no labels"));
  }
  v1::ResolveLabelRequest request;
  request.set_text(std::string(text));
  *request.mutable_known_labels() = labels->labels();
  request.set_max_suggestions(max_suggestions);
  absl::StatusOr<v1::ResolveLabelResponse> resolved = reasoning_->ResolveLabel(request);
  if (resolved.ok()) {
    out.set_resolved_label(resolved->resolved_label());
    out.set_match(resolved->match());
    *out.mutable_suggestions() = resolved->suggestions();
    return out;
  }
  if (resolved.status().code() == absl::StatusCode::kInvalidArgument) return resolved.status();
  // Reasoning down: a search can still run (degraded), but only for a label known as written.
  const std::string wanted = absl::AsciiStrToLower(absl::StripAsciiWhitespace(text));
  for (const std::string& label : labels->labels()) {
    if (absl::AsciiStrToLower(label) == wanted) {
      out.set_resolved_label(label);
      out.set_match(label == text ? v1::LABEL_MATCH_EXACT : v1::LABEL_MATCH_NORMALIZED);
      return out;
    }
  }
  return absl::UnavailableError(absl::StrCat(
      "cannot resolve \"", text, "\" to a detector label: ", resolved.status().message()));
}

absl::Status UnknownTargetError(absl::string_view text,
                                const v1::ResolveTargetResponse& resolution) {
  const absl::Status unknown = absl::FailedPreconditionError(
      absl::StrCat("the detector (", resolution.detector(), ") knows no label matching \"", text,
                   "\"; nearest: ", absl::StrJoin(resolution.suggestions(), ", ")));
  return runtime::WithFieldViolation(
      runtime::WithErrorInfo(unknown, "UNKNOWN_TARGET",
                             {{"target_label", std::string(text)},
                              {"suggestions", absl::StrJoin(resolution.suggestions(), ",")}}),
      "target_label", unknown.message());
}

}  // namespace losae::orchestrator
