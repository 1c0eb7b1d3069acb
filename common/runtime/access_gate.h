// The admission check of an API: a valid bearer token (when tokens are configured), then the
// caller's request rate. Services call Admit() first thing in every method; health checks are a
// separate service and stay open.
#ifndef LOSAE_COMMON_RUNTIME_ACCESS_GATE_H_
#define LOSAE_COMMON_RUNTIME_ACCESS_GATE_H_

#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "common/config/flags.h"
#include "common/security/access.h"

namespace grpc {
class ServerContext;
class Status;
}  // namespace grpc
namespace prometheus {
class Registry;
template <typename T>
class Family;
class Counter;
}  // namespace prometheus

namespace losae::runtime {

struct AccessConfig {
  // Empty: no authentication (a trusted network); otherwise every call needs one of its tokens.
  std::string tokens_file;
  bool rate_limit = true;
  security::RateLimitConfig limits;
  // Failed authentications per host and per presented token: a burst, then this rate. Over it,
  // calls are refused (RESOURCE_EXHAUSTED) as if their token were wrong, so tokens cannot be
  // guessed quickly, except a client whose token authenticated within known_client_window: a
  // neighbour on the same host (one NAT) sending wrong tokens does not lock it out.
  security::RateLimitConfig auth_failures = {1, 10};
  absl::Duration known_client_window = absl::Hours(1);
  // gRPC reflection cannot check tokens: with tokens configured it is served only if asked for.
  bool reflection_without_token = false;

  absl::Status Validate() const;
};

// --auth_tokens_file, --rate_limit, --rate_limit_rps, --rate_limit_burst,
// --auth_failures_per_second, --auth_failure_burst, --auth_known_client_window,
// --reflection_without_token.
void AddAccessFlags(config::FlagSet& flags, AccessConfig* config);

// Whether to serve reflection: as `reflection` asks, unless tokens are required and reflection
// without a token was not allowed.
bool ServeReflection(const AccessConfig& access, bool reflection);

class AccessGate {
 public:
  static absl::StatusOr<std::unique_ptr<AccessGate>> Create(const AccessConfig& config,
                                                            prometheus::Registry& registry,
                                                            const std::string& api);
  // OK, UNAUTHENTICATED (no or a wrong token) or RESOURCE_EXHAUSTED (over the caller's rate, or
  // too many failed authentications from its host).
  // Clients are told apart by their token's name, or without tokens by their host.
  grpc::Status Admit(const grpc::ServerContext& context);

 private:
  AccessGate(std::optional<security::TokenAuthenticator> tokens,
             std::unique_ptr<security::RateLimiter> limiter,
             std::unique_ptr<security::LoginThrottle> logins,
             prometheus::Family<prometheus::Counter>& rejected, std::string api);
  std::optional<security::TokenAuthenticator> tokens_;
  std::unique_ptr<security::RateLimiter> limiter_;
  std::unique_ptr<security::LoginThrottle> logins_;
  prometheus::Family<prometheus::Counter>& rejected_;
  std::string api_;
};

// The gate's Admit, or OK without a gate (a service started without access control, as in tests).
grpc::Status Admit(AccessGate* gate, const grpc::ServerContext& context);

// The access gate of a service's main: its flags' tokens and limits for `api`, `reflection` turned
// off as ServeReflection says; or the error (logged) to exit with.
absl::StatusOr<std::unique_ptr<AccessGate>> MakeAccessGate(const AccessConfig& config,
                                                           const std::string& api,
                                                           bool* reflection);

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_ACCESS_GATE_H_
