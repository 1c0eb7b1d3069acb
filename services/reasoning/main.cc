// losae-reasoning: p(target | seen object) from an LLM's log-probabilities or the offline scorer
// (port 50053, metrics 9103).
#include "common/config/flags.h"
#include "common/runtime/access_gate.h"
#include "common/logging/log.h"
#include "common/runtime/metrics.h"
#include "common/runtime/server.h"
#include "services/reasoning/service/prometheus_observer.h"
#include "services/reasoning/service/reasoning_service.h"

int main(int argc, char** argv) {
  using losae::reasoning::ReasoningConfig;
  losae::runtime::BlockShutdownSignals();
  losae::runtime::ServerOptions options =
      losae::runtime::DefaultServerOptions("reasoning", 50053, 9103);
  ReasoningConfig config;
  std::string api_key_file;
  std::string llm_base_url;
  losae::config::FlagSet flags("losae-reasoning",
                               "Scores p(target | seen object) with an LLM or offline.");
  losae::runtime::AddServerFlags(flags, &options);
  // Called by the orchestrator (and ops tools): per-client rate limits only if asked for.
  losae::runtime::AccessConfig access;
  access.rate_limit = false;
  losae::runtime::AddAccessFlags(flags, &access);
  flags.AddString("backend", &config.backend,
                  "offline | openai | cache (default: openai when an LLM is configured, else "
                  "offline)");
  flags.AddString("llm_base_url", &llm_base_url,
                  "OpenAI-compatible endpoint, e.g. https://api.openai.com/v1 or "
                  "http://127.0.0.1:8080/v1");
  flags.AddString("llm_model", &config.openai.model, "chat model");
  flags.AddString("llm_api_key_file", &api_key_file,
                  "file holding the API key (default: $OPENAI_API_KEY)");
  flags.AddString("llm_embeddings_model", &config.openai.embeddings_model,
                  "embeddings model for Similarity (empty: GloVe)");
  flags.AddInt("llm_max_in_flight", &config.openai.max_in_flight,
               "concurrent LLM requests per query");
  flags.AddInt("llm_max_tokens", &config.openai.max_tokens, "completion-token cap");
  flags.AddString("llm_prompt_mode", &config.openai.prompt_mode,
                  "choice (one request per search: numbered options, read from top_logprobs) | "
                  "per_object (the paper's prompts, one request per seen label)");
  flags.AddInt("llm_choice_batch_size", &config.openai.choice_batch_size,
               "options per choice request, 2..19 (9 for models whose tokenizer splits numbers "
               "into digits)");
  flags.AddInt("llm_max_attempts", &config.retry.max_attempts, "attempts per LLM request");
  flags.AddDuration("llm_request_timeout", &config.retry.per_request_timeout,
                    "timeout of one LLM request attempt");
  flags.AddInt("llm_breaker_failures", &config.breaker.failure_threshold,
               "consecutive failed LLM calls that open the circuit breaker");
  flags.AddDuration("llm_breaker_open_for", &config.breaker.open_for,
                    "how long the breaker stays open");
  flags.AddString("on_llm_failure", &config.on_llm_failure,
                  "fallback (answer offline, degraded) or fail (UNAVAILABLE)");
  flags.AddString("cache_path", &config.cache_path, "SQLite cache of LLM answers (empty: none)");
  flags.AddString("embeddings", &config.embeddings_path,
                  "word-vector file (default: the data directory's glove-100d.bin)");
  flags.AddString("wordnet_dir", &config.wordnet_dir, "WordNet database directory");
  flags.AddDuration("default_deadline", &config.default_deadline,
                    "deadline for calls that come without one");
  losae::config::ParseOrExit(flags, argc, argv);
  if (absl::Status status = losae::runtime::ConfigureProcess(options); !status.ok()) {
    losae::log::Error("invalid configuration", {{"error", status}});
    return 2;
  }
  absl::StatusOr<std::string> key = losae::reasoning::LoadApiKey(api_key_file);
  if (!key.ok()) {
    losae::log::Error("invalid configuration", {{"error", key.status()}});
    return 2;
  }
  config.openai.api_key = *key;
  config.openai.base_url = llm_base_url;
  losae::reasoning::PrometheusLlmObserver observer(*losae::runtime::MetricsRegistry());
  absl::StatusOr<losae::reasoning::ScorerSet> scorers =
      losae::reasoning::BuildScorers(config, &observer);
  if (!scorers.ok()) {
    losae::log::Error("cannot start the reasoning backends", {{"error", scorers.status()}});
    return 1;
  }
  losae::log::Info("reasoning backends ready", {{"default", scorers->default_backend()},
                                                {"llm", config.llm_configured()},
                                                {"model", config.openai.model},
                                                {"api_key_set", !config.openai.api_key.empty()},
                                                {"cache", config.cache_path}});
  losae::reasoning::ReasoningServiceImpl service(*std::move(scorers), config.default_deadline);
  auto gate = losae::runtime::MakeAccessGate(access, "losae.v1.ReasoningService", &options.reflection);
  if (!gate.ok()) return 2;
  service.set_gate(gate->get());
  return losae::runtime::RunServer(
      options, {losae::runtime::ServiceOf<losae::v1::ReasoningService>(&service)});
}
