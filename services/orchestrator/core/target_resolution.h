// Which label the detector knows a worker means, before the robot moves: the detector's labels
// come from perception, the matching (case, plural, synonyms) from reasoning.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_TARGET_RESOLUTION_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_TARGET_RESOLUTION_H_

#include <mutex>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/clients.h"

namespace losae::orchestrator {

// Resolves through the two services. The detector's labels are kept from the last answer, so a
// perception restart does not block a search (the episode then copes with perception itself).
class TargetResolver {
 public:
  TargetResolver(ReasoningClient* reasoning, PerceptionClient* perception)
      : reasoning_(reasoning), perception_(perception) {}

  // OK with an empty resolved_label when nothing matches. UNAVAILABLE when perception has never
  // listed its labels, or when reasoning is down and the text is not one of them as written (up
  // to case and surrounding white space).
  absl::StatusOr<v1::ResolveTargetResponse> Resolve(absl::string_view text,
                                                    int max_suggestions = 3);

 private:
  absl::StatusOr<v1::ListLabelsResponse> Labels();

  ReasoningClient* reasoning_;
  PerceptionClient* perception_;
  std::mutex mu_;
  std::optional<v1::ListLabelsResponse> last_labels_;
};

// FAILED_PRECONDITION naming the text and the nearest known labels, with ErrorInfo
// UNKNOWN_TARGET {target_label, suggestions} and a BadRequest on target_label: what FindObject
// (a robot's or a fleet's) answers for a target the robot could never recognise.
absl::Status UnknownTargetError(absl::string_view text,
                                const v1::ResolveTargetResponse& resolution);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_TARGET_RESOLUTION_H_
