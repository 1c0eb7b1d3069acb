// A small HTTP client interface for the LLM endpoint, so retries, the circuit breaker and tests can
// wrap or replace the real libcurl transport.
#ifndef LOSAE_SERVICES_REASONING_CORE_HTTP_H_
#define LOSAE_SERVICES_REASONING_CORE_HTTP_H_

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace losae::reasoning {

struct HttpRequest {
  std::string url;
  // Sent as given; never logged (one of them carries the API key).
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  // This attempt must end by then.
  absl::Time deadline = absl::InfiniteFuture();
};

struct HttpResponse {
  long status = 0;
  std::map<std::string, std::string> headers;  // names in lower case
  std::string body;
};

class HttpTransport {
 public:
  virtual ~HttpTransport() = default;
  // An HTTP response of any status, or UNAVAILABLE (could not connect, connection dropped) or
  // DEADLINE_EXCEEDED (the attempt's deadline passed).
  virtual absl::StatusOr<HttpResponse> Post(const HttpRequest& request) = 0;
};

// libcurl, one easy handle per call (thread-safe; calls may run concurrently).
std::unique_ptr<HttpTransport> MakeCurlTransport();

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_HTTP_H_
