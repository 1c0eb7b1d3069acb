// Who may call an API and how often: bearer tokens from a file, compared in constant time, and a
// token bucket per client. Pure (no gRPC types); the service adapters pass in the header and key.
#ifndef LOSAE_COMMON_SECURITY_ACCESS_H_
#define LOSAE_COMMON_SECURITY_ACCESS_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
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
  // How long until `client`'s bucket holds a token again (zero when it does): a refused caller's
  // RetryInfo.
  absl::Duration WaitFor(const std::string& client, absl::Time now);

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

struct LoginThrottleConfig {
  // Failed authentications a host may make: a burst, then this rate.
  RateLimitConfig per_address = {1, 10};
  // The same for one presented credential (a wrong token sent again and again, from anywhere).
  RateLimitConfig per_credential = {1, 10};
  // A client that authenticated within this long is known: a host over its failure rate does not
  // lock it out (behind one NAT the whole farm is one host).
  absl::Duration known_client_window = absl::Hours(1);

  absl::Status Validate() const;
};

// Who may still try to log in. A host or a credential over its rate of failed authentications is
// refused before its token is looked at, so tokens cannot be guessed quickly; a client whose token
// authenticated recently keeps working from a throttled host, so a neighbour sending wrong tokens
// cannot lock it out. A token never seen before from a throttled host is refused like a guess until
// the host's failures slow down. Thread-safe.
class LoginThrottle {
 public:
  explicit LoginThrottle(LoginThrottleConfig config);

  // Whether a call from `address` presenting `credential` is refused (RESOURCE_EXHAUSTED): over
  // the failure rate of its host or its credential, unless `client` (the token's client when it
  // is valid) is known.
  bool Refuses(const std::string& address, absl::string_view credential,
               const std::optional<std::string>& client, absl::Time now);
  // How long until a refused call from `address` with `credential` would be looked at again.
  absl::Duration WaitFor(const std::string& address, absl::string_view credential, absl::Time now);
  // A failed authentication, counted against the host and the credential.
  void Failed(const std::string& address, absl::string_view credential, absl::Time now);
  // `client` authenticated: it is known for known_client_window.
  void Succeeded(const std::string& client, absl::Time now);

 private:
  static std::string CredentialKey(absl::string_view credential);

  LoginThrottleConfig config_;
  RateLimiter per_address_;
  RateLimiter per_credential_;
  std::mutex mu_;
  std::map<std::string, absl::Time> known_;  // client → last authenticated
};

}  // namespace losae::security

#endif  // LOSAE_COMMON_SECURITY_ACCESS_H_
