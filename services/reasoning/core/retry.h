// Retries with exponential backoff and jitter (honouring Retry-After), and a circuit breaker that
// stops hammering a dead endpoint. Both wrap an HttpTransport.
#ifndef LOSAE_SERVICES_REASONING_CORE_RETRY_H_
#define LOSAE_SERVICES_REASONING_CORE_RETRY_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <random>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "services/reasoning/core/http.h"
#include "services/reasoning/core/llm_observer.h"

namespace losae::reasoning {

struct RetryPolicy {
  int max_attempts = 4;
  absl::Duration initial_backoff = absl::Milliseconds(200);
  absl::Duration max_backoff = absl::Seconds(5);
  double multiplier = 2.0;
  // Each attempt gets at most this long (and never past the call's deadline).
  absl::Duration per_request_timeout = absl::Seconds(10);
  uint64_t jitter_seed = 0;  // 0 = from the clock

  absl::Status Validate() const;
};

// Connection errors, timeouts, 408, 409, 429 and 5xx are worth another attempt; 400, 401, 403,
// 404 and other 4xx are not.
bool IsRetryableHttpStatus(long status);

// Retry-After (seconds or an HTTP date) or retry-after-ms, if the response has one.
std::optional<absl::Duration> RetryAfter(const HttpResponse& response, absl::Time now);

// Sleeps, interruptibly in tests.
using Sleeper = std::function<void(absl::Duration)>;

class RetryingTransport final : public HttpTransport {
 public:
  RetryingTransport(std::shared_ptr<HttpTransport> inner, RetryPolicy policy,
                    LlmObserver* observer = nullptr, Sleeper sleep = nullptr);
  // The final response (which may be a non-retryable or exhausted error status) or error.
  absl::StatusOr<HttpResponse> Post(const HttpRequest& request) override;

 private:
  absl::Duration Backoff(int attempt);

  std::shared_ptr<HttpTransport> inner_;
  RetryPolicy policy_;
  LlmObserver* observer_;
  Sleeper sleep_;
  std::mutex mu_;
  std::mt19937_64 rng_;
};

struct CircuitBreakerConfig {
  // Consecutive failed calls (after their retries) that open the circuit.
  int failure_threshold = 5;
  // How long it stays open before one probe call is let through.
  absl::Duration open_for = absl::Seconds(30);
};

// Outside the retries: a call is one request with all its attempts. While open, calls fail at
// once with UNAVAILABLE.
class CircuitBreakerTransport final : public HttpTransport {
 public:
  CircuitBreakerTransport(std::shared_ptr<HttpTransport> inner, CircuitBreakerConfig config,
                          LlmObserver* observer = nullptr,
                          std::function<absl::Time()> clock = nullptr);
  absl::StatusOr<HttpResponse> Post(const HttpRequest& request) override;
  bool open() const;

 private:
  std::shared_ptr<HttpTransport> inner_;
  CircuitBreakerConfig config_;
  LlmObserver* observer_;
  std::function<absl::Time()> clock_;
  mutable std::mutex mu_;
  int consecutive_failures_ = 0;
  absl::Time open_until_ = absl::InfinitePast();
  bool probing_ = false;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_RETRY_H_
