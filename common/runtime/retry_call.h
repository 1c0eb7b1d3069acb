// A gRPC call tried again while it answers UNAVAILABLE (the service restarting, the network
// dropping for a moment), with doubling backoff; any other answer is final. Header only, with
// losae::grpc_status (gRPC, absl::time).
#ifndef LOSAE_COMMON_RUNTIME_RETRY_CALL_H_
#define LOSAE_COMMON_RUNTIME_RETRY_CALL_H_

#include <algorithm>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/status.h"

namespace losae::runtime {

// `attempt` makes the call once (with a ClientContext of its own: a context serves one call)
// and returns its status; it runs at most `attempts` times (at least once), `first_backoff`
// after the first UNAVAILABLE, twice that after the second, and so on.
template <typename Attempt>
grpc::Status CallRetryingUnavailable(int attempts, absl::Duration first_backoff, Attempt attempt) {
  absl::Duration backoff = first_backoff;
  grpc::Status status;
  for (int tried = 1; tried <= std::max(1, attempts); ++tried) {
    status = attempt();
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE) return status;
    if (tried < attempts) {
      absl::SleepFor(backoff);
      backoff = backoff * 2;
    }
  }
  return status;
}

// A unary call so retried, each attempt with a fresh context whose deadline is `deadline` from
// its start and a cleared `response`: `invoke(context, response)` makes the call.
template <typename Response, typename Invoke>
grpc::Status CallUnaryRetryingUnavailable(int attempts, absl::Duration first_backoff,
                                          absl::Duration deadline, Response* response,
                                          Invoke invoke) {
  return CallRetryingUnavailable(attempts, first_backoff, [&] {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + deadline));
    response->Clear();
    return invoke(&context, response);
  });
}

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_RETRY_CALL_H_
