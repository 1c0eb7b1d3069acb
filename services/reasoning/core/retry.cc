#include "services/reasoning/core/retry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"

namespace losae::reasoning {

LlmObserver& NoLlmObserver() {
  static LlmObserver* observer = new LlmObserver();
  return *observer;
}

absl::Status RetryPolicy::Validate() const {
  if (max_attempts < 1 || max_attempts > 20) {
    return absl::InvalidArgumentError("llm_max_attempts must be within 1..20");
  }
  if (initial_backoff < absl::ZeroDuration() || max_backoff < initial_backoff) {
    return absl::InvalidArgumentError("backoff must satisfy 0 <= initial <= max");
  }
  if (!(multiplier >= 1)) return absl::InvalidArgumentError("backoff multiplier must be >= 1");
  if (per_request_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("llm_request_timeout must be positive");
  }
  return absl::OkStatus();
}

bool IsRetryableHttpStatus(long status) {
  return status == 408 || status == 409 || status == 429 || (status >= 500 && status <= 599);
}

std::optional<absl::Duration> RetryAfter(const HttpResponse& response, absl::Time now) {
  auto ms = response.headers.find("retry-after-ms");
  if (ms != response.headers.end()) {
    double value = 0;
    if (absl::SimpleAtod(ms->second, &value) && value >= 0 && std::isfinite(value)) {
      return absl::Milliseconds(value);
    }
  }
  auto after = response.headers.find("retry-after");
  if (after == response.headers.end()) return std::nullopt;
  double seconds = 0;
  if (absl::SimpleAtod(after->second, &seconds) && seconds >= 0 && std::isfinite(seconds)) {
    return absl::Seconds(seconds);
  }
  absl::string_view date = absl::StripAsciiWhitespace(after->second);
  absl::ConsumeSuffix(&date, " GMT");
  absl::Time when;
  std::string error;
  if (absl::ParseTime("%a, %d %b %Y %H:%M:%S", date, absl::UTCTimeZone(), &when, &error)) {
    return std::max(absl::ZeroDuration(), when - now);
  }
  return std::nullopt;
}

namespace {

std::string OutcomeOf(const absl::StatusOr<HttpResponse>& result) {
  if (!result.ok()) {
    return result.status().code() == absl::StatusCode::kDeadlineExceeded ? "timeout" : "connection";
  }
  if (result->status >= 200 && result->status < 300) return "ok";
  if (result->status == 429) return "http_429";
  if (result->status >= 500) return "http_5xx";
  return "http_4xx";
}

bool Retryable(const absl::StatusOr<HttpResponse>& result) {
  if (!result.ok()) {
    return result.status().code() == absl::StatusCode::kUnavailable ||
           result.status().code() == absl::StatusCode::kDeadlineExceeded;
  }
  return IsRetryableHttpStatus(result->status);
}

}  // namespace

RetryingTransport::RetryingTransport(std::shared_ptr<HttpTransport> inner, RetryPolicy policy,
                                     LlmObserver* observer, Sleeper sleep)
    : inner_(std::move(inner)),
      policy_(policy),
      observer_(observer != nullptr ? observer : &NoLlmObserver()),
      sleep_(sleep ? std::move(sleep)
                   : [](absl::Duration
                            d) { std::this_thread::sleep_for(absl::ToChronoNanoseconds(d)); }),
      rng_(policy.jitter_seed != 0 ? policy.jitter_seed
                                   : static_cast<uint64_t>(absl::ToUnixNanos(absl::Now()))) {}

absl::Duration RetryingTransport::Backoff(int attempt) {
  const double base =
      absl::ToDoubleSeconds(policy_.initial_backoff) * std::pow(policy_.multiplier, attempt - 1);
  const double capped = std::min(base, absl::ToDoubleSeconds(policy_.max_backoff));
  std::lock_guard<std::mutex> lock(mu_);
  // "Equal jitter": half fixed, half random, so retries of many labels spread out.
  std::uniform_real_distribution<double> jitter(0.5, 1.0);
  return absl::Seconds(capped * jitter(rng_));
}

absl::StatusOr<HttpResponse> RetryingTransport::Post(const HttpRequest& request) {
  absl::StatusOr<HttpResponse> result = absl::UnavailableError("not attempted");
  for (int attempt = 1; attempt <= policy_.max_attempts; ++attempt) {
    const absl::Time now = absl::Now();
    if (now >= request.deadline) {
      if (attempt == 1) return absl::DeadlineExceededError("no time left for the LLM request");
      break;
    }
    HttpRequest bounded = request;
    bounded.deadline = std::min(request.deadline, now + policy_.per_request_timeout);
    result = inner_->Post(bounded);
    observer_->Request(OutcomeOf(result), absl::ToDoubleSeconds(absl::Now() - now));
    if (!Retryable(result) || attempt == policy_.max_attempts) break;
    absl::Duration wait = Backoff(attempt);
    if (result.ok()) {
      if (std::optional<absl::Duration> after = RetryAfter(*result, absl::Now())) {
        wait = std::max(wait, std::min(*after, policy_.max_backoff * 6));
      }
    }
    if (absl::Now() + wait >= request.deadline) break;  // the next attempt could not finish
    observer_->Retry();
    sleep_(wait);
  }
  return result;
}

CircuitBreakerTransport::CircuitBreakerTransport(std::shared_ptr<HttpTransport> inner,
                                                 CircuitBreakerConfig config, LlmObserver* observer,
                                                 std::function<absl::Time()> clock)
    : inner_(std::move(inner)),
      config_(config),
      observer_(observer != nullptr ? observer : &NoLlmObserver()),
      clock_(clock ? std::move(clock) : [] { return absl::Now(); }) {}

bool CircuitBreakerTransport::open() const {
  std::lock_guard<std::mutex> lock(mu_);
  return clock_() < open_until_;
}

absl::StatusOr<HttpResponse> CircuitBreakerTransport::Post(const HttpRequest& request) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    const absl::Time now = clock_();
    const bool half_open = consecutive_failures_ >= config_.failure_threshold && now >= open_until_;
    if (now < open_until_ || (half_open && probing_)) {
      observer_->Request("circuit_open", 0);
      return absl::UnavailableError(
          absl::StrCat("circuit breaker open: the LLM endpoint failed ", consecutive_failures_,
                       " calls in a row; not calling it again before ",
                       absl::FormatTime("%H:%M:%S", open_until_, absl::UTCTimeZone()), " UTC"));
    }
    if (half_open) probing_ = true;
  }
  absl::StatusOr<HttpResponse> result = inner_->Post(request);
  const bool failed =
      !result.ok() || result->status >= 500 || result->status == 429 || result->status == 408;
  // The caller's deadline running out is the caller's choice, not the endpoint's fault: it
  // neither opens the circuit nor counts as a success.
  const bool callers_deadline = !result.ok() &&
                                result.status().code() == absl::StatusCode::kDeadlineExceeded &&
                                absl::Now() >= request.deadline - absl::Milliseconds(20);
  std::lock_guard<std::mutex> lock(mu_);
  probing_ = false;
  if (callers_deadline) return result;
  if (failed) {
    ++consecutive_failures_;
    if (consecutive_failures_ >= config_.failure_threshold) {
      open_until_ = clock_() + config_.open_for;
    }
  } else {
    consecutive_failures_ = 0;
    open_until_ = absl::InfinitePast();
  }
  return result;
}

}  // namespace losae::reasoning
