#include "services/reasoning/service/prometheus_observer.h"

#include <string>

namespace losae::reasoning {

PrometheusLlmObserver::PrometheusLlmObserver(prometheus::Registry& registry)
    : requests_(prometheus::BuildCounter()
                    .Name("losae_llm_requests_total")
                    .Help("HTTP requests to the LLM endpoint (each attempt), by outcome.")
                    .Register(registry)),
      latency_(prometheus::BuildHistogram()
                   .Name("losae_llm_request_seconds")
                   .Help("Latency of LLM requests (each attempt).")
                   .Register(registry)
                   .Add({}, prometheus::Histogram::BucketBoundaries{0.05, 0.1, 0.25, 0.5, 1, 2, 5,
                                                                    10, 30, 60})),
      retries_(prometheus::BuildCounter()
                   .Name("losae_llm_retries_total")
                   .Help("LLM requests retried after a retryable failure.")
                   .Register(registry)
                   .Add({})),
      tokens_(prometheus::BuildCounter()
                  .Name("losae_llm_tokens_total")
                  .Help("Tokens reported by the LLM endpoint, by kind (prompt, completion).")
                  .Register(registry)),
      cache_hits_(prometheus::BuildCounter()
                      .Name("losae_reasoning_cache_hits_total")
                      .Help("Scores answered from the LLM cache.")
                      .Register(registry)
                      .Add({})),
      cache_misses_(prometheus::BuildCounter()
                        .Name("losae_reasoning_cache_misses_total")
                        .Help("Scores not found in the LLM cache.")
                        .Register(registry)
                        .Add({})),
      degraded_(prometheus::BuildCounter()
                    .Name("losae_reasoning_degraded_total")
                    .Help("Answers given by the offline scorer because the LLM failed.")
                    .Register(registry)
                    .Add({})) {
  for (const char* outcome : {"ok", "http_429", "http_5xx", "http_4xx", "timeout", "connection",
                              "circuit_open", "bad_response"}) {
    requests_.Add({{"outcome", outcome}});
  }
}

void PrometheusLlmObserver::Request(absl::string_view outcome, double seconds) {
  requests_.Add({{"outcome", std::string(outcome)}}).Increment();
  if (outcome != "circuit_open" && outcome != "bad_response") latency_.Observe(seconds);
}
void PrometheusLlmObserver::Retry() { retries_.Increment(); }
void PrometheusLlmObserver::Tokens(int prompt, int completion) {
  tokens_.Add({{"kind", "prompt"}}).Increment(prompt);
  tokens_.Add({{"kind", "completion"}}).Increment(completion);
}
void PrometheusLlmObserver::CacheHit() { cache_hits_.Increment(); }
void PrometheusLlmObserver::CacheMiss() { cache_misses_.Increment(); }
void PrometheusLlmObserver::Degraded() { degraded_.Increment(); }

}  // namespace losae::reasoning
