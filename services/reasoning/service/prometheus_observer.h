// The LLM path's hooks as Prometheus metrics.
#ifndef LOSAE_SERVICES_REASONING_SERVICE_PROMETHEUS_OBSERVER_H_
#define LOSAE_SERVICES_REASONING_SERVICE_PROMETHEUS_OBSERVER_H_

#include <memory>

#include "prometheus/counter.h"
#include "prometheus/family.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"
#include "services/reasoning/core/llm_observer.h"

namespace losae::reasoning {

class PrometheusLlmObserver final : public LlmObserver {
 public:
  explicit PrometheusLlmObserver(prometheus::Registry& registry);
  void Request(absl::string_view outcome, double seconds) override;
  void Retry() override;
  void Tokens(int prompt, int completion) override;
  void CacheHit() override;
  void CacheMiss() override;
  void Degraded() override;

 private:
  prometheus::Family<prometheus::Counter>& requests_;
  prometheus::Histogram& latency_;
  prometheus::Counter& retries_;
  prometheus::Family<prometheus::Counter>& tokens_;
  prometheus::Counter& cache_hits_;
  prometheus::Counter& cache_misses_;
  prometheus::Counter& degraded_;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_SERVICE_PROMETHEUS_OBSERVER_H_
