// libFuzzer: what an LLM endpoint sends back (the network, not us): Chat Completions bodies in
// both prompt modes, stated probabilities, per-object answers.
#include <cstddef>
#include <cstdint>
#include <string>

#include "services/reasoning/core/openai_scorer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view body(reinterpret_cast<const char*>(data), size);
  (void)losae::reasoning::ParseChatResponse(body);
  const int options = size == 0 ? 1 : 1 + data[0] % 19;
  absl::StatusOr<losae::reasoning::ChoiceAnswer> choice =
      losae::reasoning::ParseChoiceResponse(body, options);
  if (choice.ok()) (void)losae::reasoning::ChoiceDistribution(*choice, options);
  (void)losae::reasoning::ParseProbability(body);
  (void)losae::reasoning::AnswerNamesLabel(body, "tool table");
  return 0;
}
