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

  absl::Status Validate() const;
};

// --auth_tokens_file, --rate_limit, --rate_limit_rps, --rate_limit_burst.
void AddAccessFlags(config::FlagSet& flags, AccessConfig* config);

class AccessGate {
 public:
  static absl::StatusOr<std::unique_ptr<AccessGate>> Create(const AccessConfig& config,
                                                            prometheus::Registry& registry,
                                                            const std::string& api);
  // OK, UNAUTHENTICATED (no or a wrong token) or RESOURCE_EXHAUSTED (over the caller's rate).
  // Clients are told apart by their token's name, or without tokens by their host.
  grpc::Status Admit(const grpc::ServerContext& context);

 private:
  AccessGate(std::optional<security::TokenAuthenticator> tokens,
             std::unique_ptr<security::RateLimiter> limiter,
             prometheus::Family<prometheus::Counter>& rejected, std::string api);
  std::optional<security::TokenAuthenticator> tokens_;
  std::unique_ptr<security::RateLimiter> limiter_;
  prometheus::Family<prometheus::Counter>& rejected_;
  std::string api_;
};

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_ACCESS_GATE_H_
