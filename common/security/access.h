// Who may call an API and how often: bearer tokens from a file, compared in constant time, and a
// token bucket per client. Pure (no gRPC types); the service adapters pass in the header and key.
#ifndef LOSAE_COMMON_SECURITY_ACCESS_H_
#define LOSAE_COMMON_SECURITY_ACCESS_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace losae::security {

// Equal contents, in time that depends only on the lengths, not on where they differ.
bool ConstantTimeEquals(absl::string_view a, absl::string_view b);

// Tokens file: one token per line, optionally "client-name:token"; blank lines and lines starting
// with '#' are ignored. Tokens never appear in errors or logs; clients are named by their name (or
// "token-N", the line's number among the tokens).
class TokenAuthenticator {
 public:
  static absl::StatusOr<TokenAuthenticator> FromFile(const std::string& path);
  static absl::StatusOr<TokenAuthenticator> FromText(absl::string_view text);

  // `authorization` is the request's "authorization" header ("Bearer <token>"). Returns the
  // client's name, or UNAUTHENTICATED saying what was wrong (never echoing the token).
  absl::StatusOr<std::string> Authenticate(absl::string_view authorization) const;
  size_t size() const { return clients_.size(); }

 private:
  struct Client {
    std::string name;
    std::string token;
  };
  std::vector<Client> clients_;
};

struct RateLimitConfig {
  double requests_per_second = 20;  // refill rate of each client's bucket
  double burst = 40;                // bucket size: calls a client may make at once
  size_t max_clients = 10000;       // idle buckets beyond this are forgotten (full buckets)

  absl::Status Validate() const;
};

// A token bucket per client key. Thread-safe.
class RateLimiter {
 public:
  explicit RateLimiter(RateLimitConfig config) : config_(config) {}
  // Takes one token from `client`'s bucket; false when it is empty (the call must be refused).
  bool Allow(const std::string& client, absl::Time now);
  // Whether `client`'s bucket holds a token now, without taking it.
  bool HasCapacity(const std::string& client, absl::Time now);

 private:
  struct Bucket {
    double tokens;
    absl::Time updated;
  };
  // What `bucket` holds at `now`: refilled at the configured rate, never above the burst.
  double TokensAt(const Bucket& bucket, absl::Time now) const;

  RateLimitConfig config_;
  std::mutex mu_;
  std::map<std::string, Bucket> buckets_;
};

}  // namespace losae::security

#endif  // LOSAE_COMMON_SECURITY_ACCESS_H_
