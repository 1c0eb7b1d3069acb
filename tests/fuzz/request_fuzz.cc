// libFuzzer: what a client sends: labels and places for ScoreObjects (one per line, a blank line
// between the seen labels and the places), and page tokens for the orchestrator's lists.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "services/orchestrator/core/page_token.h"
#include "services/reasoning/core/request_validation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> lines = absl::StrSplit(text, '\n');
  const std::string target = lines.empty() ? "" : lines.front();
  std::vector<std::string> labels;
  std::vector<std::vector<std::string>> places(1);
  bool in_places = false;
  for (size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) {
      in_places = true;
      places.emplace_back();
      continue;
    }
    (in_places ? places.back() : labels).push_back(lines[i]);
  }
  (void)losae::reasoning::ValidateQuery(target, labels, "seen_labels");
  (void)losae::reasoning::ValidatePlaces(places);
  const std::string fingerprint = losae::orchestrator::FilterFingerprint("objects||");
  absl::StatusOr<losae::orchestrator::PagePosition> position =
      losae::orchestrator::DecodePageToken(text, fingerprint);
  if (position.ok()) (void)losae::orchestrator::EncodePageToken(*position, fingerprint);
  return 0;
}
