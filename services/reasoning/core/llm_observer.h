// Hooks the LLM path reports to (the service turns them into Prometheus metrics). No-ops by
// default.
#ifndef LOSAE_SERVICES_REASONING_CORE_LLM_OBSERVER_H_
#define LOSAE_SERVICES_REASONING_CORE_LLM_OBSERVER_H_

#include "absl/strings/string_view.h"

namespace losae::reasoning {

class LlmObserver {
 public:
  virtual ~LlmObserver() = default;
  // outcome: "ok", "http_429", "http_5xx", "http_4xx", "timeout", "connection", "circuit_open",
  // "bad_response".
  virtual void Request(absl::string_view outcome, double seconds) {}
  virtual void Retry() {}
  virtual void Tokens(int prompt, int completion) {}
  virtual void CacheHit() {}
  virtual void CacheMiss() {}
  virtual void Degraded() {}
};

// A shared do-nothing observer.
LlmObserver& NoLlmObserver();

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_LLM_OBSERVER_H_
