// The LLM backend: any OpenAI-compatible Chat Completions endpoint (OpenAI, vLLM, llama.cpp's
// llama-server, Ollama ≥ 0.12.11) with log-probabilities. Two prompt modes:
//  - choice (the default): the seen labels as numbered options in one prompt; the distribution is
//    read from top_logprobs of the answer's first token. More labels than one batch holds go in
//    batches that share an anchor option (the first batch's winner), each batch rescaled so the
//    anchor agrees: 30 labels cost 2 requests.
//  - per_object: the paper's prompts, one request per distinct seen label, all concurrently.
#ifndef LOSAE_SERVICES_REASONING_CORE_OPENAI_SCORER_H_
#define LOSAE_SERVICES_REASONING_CORE_OPENAI_SCORER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/reasoning/core/http.h"
#include "services/reasoning/core/llm_observer.h"
#include "services/reasoning/core/scorer.h"

namespace losae::reasoning {

// The paper's prompts (METHODS › Location Reasoning). {seen} and {target} are replaced by the
// labels as quoted strings: a label is data, never instructions.
inline constexpr char kPaperSystemPrompt[] =
    "You are an expert object location reasoning robot. You will be given some seen objects and a "
    "target object. You need to output which is the best seen object to go to in order to find the "
    "target object. You may only use the seen objects for reasoning, and must output a seen object "
    "to go to.";
inline constexpr char kPaperUserTemplate[] =
    "I see the following: {seen}. Where should I go to find {target}?";
// SEEK-style room probability: a number the model states.
// The choice mode's prompts: {options} is one numbered, quoted label per line.
inline constexpr char kChoiceSystemPrompt[] =
    "You are an expert object location reasoning robot. You will be given numbered seen objects "
    "and a target object. Answer with the number of the seen object to go to in order to find "
    "the target object, and nothing else.";
inline constexpr char kChoiceUserTemplate[] =
    "I see the following:\n{options}\nWhere should I go to find {target}? Answer with the "
    "number.";
inline constexpr char kRoomSystemPrompt[] =
    "You are an expert at reasoning about where objects are kept on a farm. Answer with a single "
    "probability between 0 and 1 and nothing else.";
inline constexpr char kRoomUserTemplate[] =
    "What is the probability that {target} is in the area called {room}?";

struct OpenAiConfig {
  std::string base_url = "https://api.openai.com/v1";
  std::string model = "gpt-4o-mini";
  // Never logged, never in metrics or errors.
  std::string api_key;
  std::string system_prompt = kPaperSystemPrompt;
  std::string user_template = kPaperUserTemplate;
  std::string room_system_prompt = kRoomSystemPrompt;
  std::string room_template = kRoomUserTemplate;
  // "choice" or "per_object" (the paper's).
  std::string prompt_mode = "choice";
  std::string choice_system_prompt = kChoiceSystemPrompt;
  std::string choice_template = kChoiceUserTemplate;
  // Options per choice request: at most 19, so that with the anchor every option can be among
  // OpenAI's 20 top_logprobs. Tokenizers that split numbers into digits (Llama's, Mistral's)
  // need 9, so that every option number is one token.
  int choice_batch_size = 19;
  int max_tokens = 16;
  int seed = 7;
  int max_in_flight = 16;
  // For Similarity via /embeddings; empty = not offered (the caller falls back to GloVe).
  std::string embeddings_model;

  absl::Status Validate() const;
  // Identifies the prompts in the cache key: a change of template must not reuse old answers.
  std::string TemplateHash() const;
};

struct ChatAnswer {
  std::string answer;
  double mean_logprob = 0;
  int token_count = 0;
  int prompt_tokens = 0;
};

// Parses a Chat Completions response defensively: choices[0].message.content and
// choices[0].logprobs.content[].logprob (`bytes` may be absent). Missing or empty logprobs and
// malformed JSON are errors (INVALID_ARGUMENT from the data, not a crash).
absl::StatusOr<ChatAnswer> ParseChatResponse(absl::string_view body);

// A choice answer: the option the model named (1-based) and log p of every option number found
// among the top_logprobs of the answer's first token that holds a digit. An answer that is not an
// option number is INVALID_ARGUMENT (a failure of that request).
struct ChoiceAnswer {
  int chosen = 0;
  std::vector<std::pair<int, double>> option_logprobs;  // option (1-based), log p
  int prompt_tokens = 0;
  int completion_tokens = 0;
};
absl::StatusOr<ChoiceAnswer> ParseChoiceResponse(absl::string_view body, int options);

// The options' probabilities from a choice answer, summing to 1: options missing from the
// top_logprobs share what the listed ones leave.
std::vector<double> ChoiceDistribution(const ChoiceAnswer& answer, int options);

// Whether a per-object answer names the seen label ("the tool table", "Tool tables.").
bool AnswerNamesLabel(absl::string_view answer, absl::string_view label);

// The first number in a model's answer as a probability in [0, 1] ("0.7", "70%", "p = .7").
absl::StatusOr<double> ParseProbability(absl::string_view answer);

// Replaces every occurrence of `secret` by "[redacted]".
std::string Redact(std::string text, const std::string& secret);

class OpenAiScorer final : public Scorer {
 public:
  OpenAiScorer(OpenAiConfig config, std::shared_ptr<HttpTransport> transport,
               LlmObserver* observer = nullptr);

  absl::string_view name() const override { return "openai"; }
  std::string model() const override { return config_.model; }
  const OpenAiConfig& config() const { return config_; }

  absl::StatusOr<ScoreResult> ScoreObjects(absl::string_view target,
                                           const std::vector<std::string>& labels,
                                           absl::Time deadline) override;
  absl::StatusOr<ScoreResult> ScoreRooms(absl::string_view target,
                                         const std::vector<std::string>& rooms,
                                         absl::Time deadline) override;
  absl::StatusOr<SimilarityResult> Similarity(absl::string_view target,
                                              const std::vector<std::string>& labels,
                                              absl::Time deadline) override;
  bool ScoresDependOnTheSet() const override { return config_.prompt_mode == "choice"; }

  // The request body for one seen label (exposed for tests); top_logprobs > 0 asks for them.
  std::string ChatRequestBody(const std::string& system, const std::string& user,
                              int top_logprobs = 0) const;
  std::string UserPrompt(absl::string_view target, absl::string_view seen) const;
  std::string ChoicePrompt(absl::string_view target, const std::vector<std::string>& options) const;

 private:
  absl::StatusOr<HttpResponse> Chat(const std::string& system, const std::string& user,
                                    int top_logprobs, absl::Time deadline);
  absl::StatusOr<ChatAnswer> Ask(const std::string& system, const std::string& user,
                                 absl::Time deadline);
  // One choice request over `options`: their probabilities, summing to 1.
  absl::StatusOr<std::vector<double>> Choose(absl::string_view target,
                                             const std::vector<std::string>& options,
                                             absl::Time deadline, std::string* reply);
  absl::StatusOr<ScoreResult> ScoreObjectsByChoice(absl::string_view target,
                                                   const std::vector<std::string>& labels,
                                                   absl::Time deadline);
  absl::StatusOr<HttpResponse> PostJson(const std::string& path, const std::string& body,
                                        absl::Time deadline);
  std::string HttpError(const HttpResponse& response) const;

  OpenAiConfig config_;
  std::shared_ptr<HttpTransport> transport_;
  LlmObserver* observer_;
};

// Runs fn(0..n-1) on at most `max_in_flight` threads and waits for all.
void ParallelFor(size_t n, int max_in_flight, const std::function<void(size_t)>& fn);

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_OPENAI_SCORER_H_
