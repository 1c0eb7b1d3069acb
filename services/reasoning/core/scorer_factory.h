// The reasoning backends by name, built from the configuration: "offline" (embedded), "openai"
// (the LLM, with retries, breaker, cache and fallback), "cache" (replay of recorded LLM scores).
#ifndef LOSAE_SERVICES_REASONING_CORE_SCORER_FACTORY_H_
#define LOSAE_SERVICES_REASONING_CORE_SCORER_FACTORY_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "services/reasoning/core/http.h"
#include "services/reasoning/core/label_resolver.h"
#include "services/reasoning/core/llm_observer.h"
#include "services/reasoning/core/openai_scorer.h"
#include "services/reasoning/core/retry.h"
#include "services/reasoning/core/scorer.h"

namespace losae::reasoning {

struct ReasoningConfig {
  // "" = "openai" when an LLM is configured (a base URL or an API key), else "offline".
  std::string backend;
  std::string embeddings_path;  // "" = DefaultEmbeddingsPath()
  std::string wordnet_dir = "/usr/share/wordnet";
  // openai.base_url "" with an API key = https://api.openai.com/v1.
  OpenAiConfig openai = [] {
    OpenAiConfig c;
    c.base_url = "";
    return c;
  }();
  RetryPolicy retry;
  CircuitBreakerConfig breaker;
  // "" = no cache.
  std::string cache_path;
  // "fallback" (answer offline, degraded) or "fail" (UNAVAILABLE).
  std::string on_llm_failure = "fallback";
  // For calls that come without a deadline.
  absl::Duration default_deadline = absl::Seconds(60);

  bool llm_configured() const { return !openai.base_url.empty() || !openai.api_key.empty(); }
  absl::Status Validate() const;
};

// Reads the API key: the file when given (first line, trimmed), else $OPENAI_API_KEY.
absl::StatusOr<std::string> LoadApiKey(const std::string& key_file);

class ScorerSet {
 public:
  // INVALID_ARGUMENT for an unknown name; FAILED_PRECONDITION for a backend that is not configured.
  absl::StatusOr<Scorer*> Get(absl::string_view name) const;
  const std::string& default_backend() const { return default_; }
  std::vector<std::string> names() const;
  const LabelResolver& resolver() const { return *resolver_; }

 private:
  friend absl::StatusOr<ScorerSet> BuildScorers(const ReasoningConfig&, LlmObserver*,
                                                std::shared_ptr<HttpTransport>);
  std::map<std::string, std::shared_ptr<Scorer>, std::less<>> scorers_;
  std::string default_;
  std::shared_ptr<const LabelResolver> resolver_;
};

// `transport` replaces libcurl (tests); retries and the breaker are wrapped around it either way.
absl::StatusOr<ScorerSet> BuildScorers(const ReasoningConfig& config, LlmObserver* observer,
                                       std::shared_ptr<HttpTransport> transport = nullptr);

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_SCORER_FACTORY_H_
