#include "common/runtime/access_gate.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/logging/log.h"
#include "common/runtime/grpc_status.h"
#include "common/runtime/metrics.h"
#include "grpcpp/server_context.h"
#include "grpcpp/support/status.h"
#include "prometheus/counter.h"
#include "prometheus/family.h"
#include "prometheus/registry.h"

namespace losae::runtime {
namespace {

// "ipv4:127.0.0.1:54321" → "ipv4:127.0.0.1": one client whatever connection it calls on.
std::string PeerHost(const std::string& peer) {
  const size_t colon = peer.rfind(':');
  const size_t first = peer.find(':');
  if (colon == std::string::npos || colon == first) return peer;
  return peer.substr(0, colon);
}

}  // namespace

namespace {

security::LoginThrottleConfig ThrottleConfig(const AccessConfig& config) {
  return {config.auth_failures, config.auth_failures, config.known_client_window};
}

}  // namespace

absl::Status AccessConfig::Validate() const {
  if (absl::Status s = ThrottleConfig(*this).Validate(); !s.ok()) return s;
  if (rate_limit) return limits.Validate();
  return absl::OkStatus();
}

bool ServeReflection(const AccessConfig& access, bool reflection) {
  return reflection && (access.tokens_file.empty() || access.reflection_without_token);
}

void AddAccessFlags(config::FlagSet& flags, AccessConfig* config) {
  flags.AddString("auth_tokens_file", &config->tokens_file,
                  "file of bearer tokens (\"name:token\" per line) the API requires (empty: open)");
  flags.AddBool("rate_limit", &config->rate_limit, "limit each client's request rate");
  flags.AddDouble("rate_limit_rps", &config->limits.requests_per_second,
                  "requests per second each client may make on average");
  flags.AddDouble("rate_limit_burst", &config->limits.burst,
                  "requests a client may make at once above the average");
  flags.AddDouble("auth_failures_per_second", &config->auth_failures.requests_per_second,
                  "failed authentications a host may make per second after its burst");
  flags.AddDouble("auth_failure_burst", &config->auth_failures.burst,
                  "failed authentications a host may make at once");
  flags.AddDuration("auth_known_client_window", &config->known_client_window,
                    "a client that authenticated within this long is not locked out by failed "
                    "authentications from its host");
  flags.AddBool("reflection_without_token", &config->reflection_without_token,
                "serve gRPC reflection to anyone even when tokens are required");
}

absl::StatusOr<std::unique_ptr<AccessGate>> AccessGate::Create(const AccessConfig& config,
                                                               prometheus::Registry& registry,
                                                               const std::string& api) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  std::optional<security::TokenAuthenticator> tokens;
  if (!config.tokens_file.empty()) {
    absl::StatusOr<security::TokenAuthenticator> loaded =
        security::TokenAuthenticator::FromFile(config.tokens_file);
    if (!loaded.ok()) return loaded.status();
    tokens = *std::move(loaded);
  }
  std::unique_ptr<security::RateLimiter> limiter;
  if (config.rate_limit) limiter = std::make_unique<security::RateLimiter>(config.limits);
  auto logins = std::make_unique<security::LoginThrottle>(ThrottleConfig(config));
  auto& rejected = prometheus::BuildCounter()
                       .Name("losae_requests_rejected_total")
                       .Help("Calls refused before they ran, by reason")
                       .Register(registry);
  return std::unique_ptr<AccessGate>(new AccessGate(std::move(tokens), std::move(limiter),
                                                    std::move(logins), rejected, api));
}

AccessGate::AccessGate(std::optional<security::TokenAuthenticator> tokens,
                       std::unique_ptr<security::RateLimiter> limiter,
                       std::unique_ptr<security::LoginThrottle> logins,
                       prometheus::Family<prometheus::Counter>& rejected, std::string api)
    : tokens_(std::move(tokens)),
      limiter_(std::move(limiter)),
      logins_(std::move(logins)),
      rejected_(rejected),
      api_(std::move(api)) {
  // Created up front so dashboards and alerts see the series at 0.
  rejected_.Add({{"api", api_}, {"reason", "unauthenticated"}});
  rejected_.Add({{"api", api_}, {"reason", "rate_limited"}});
  rejected_.Add({{"api", api_}, {"reason", "auth_throttled"}});
}

grpc::Status AccessGate::Admit(const grpc::ServerContext& context) {
  std::string client = PeerHost(context.peer());
  if (tokens_) {
    const absl::Time now = absl::Now();
    std::string authorization;
    const auto& metadata = context.client_metadata();
    if (auto it = metadata.find("authorization"); it != metadata.end()) {
      authorization.assign(it->second.data(), it->second.size());
    }
    // Checked in constant time whatever follows; whether it was right is told only to a caller
    // the throttle lets through.
    absl::StatusOr<std::string> name = tokens_->Authenticate(authorization);
    if (logins_->Refuses(client, authorization,
                         name.ok() ? std::optional<std::string>(*name) : std::nullopt, now)) {
      rejected_.Add({{"api", api_}, {"reason", "auth_throttled"}}).Increment();
      return ToGrpcStatus(WithRetryInfo(
          WithErrorInfo(absl::ResourceExhaustedError(absl::StrCat(
                            "too many failed authentications from ", client,
                            " or with this token; retry in a few seconds")),
                        "AUTH_THROTTLED"),
          std::max(absl::Seconds(1), logins_->WaitFor(client, authorization, now))));
    }
    if (!name.ok()) {
      logins_->Failed(client, authorization, now);
      rejected_.Add({{"api", api_}, {"reason", "unauthenticated"}}).Increment();
      log::Warning("call refused", {{"api", api_},
                                    {"peer", context.peer()},
                                    {"reason", std::string(name.status().message())}});
      return ToGrpcStatus(
          WithErrorInfo(name.status(), authorization.empty() ? "TOKEN_REQUIRED" : "TOKEN_INVALID"));
    }
    logins_->Succeeded(*name, now);
    client = *std::move(name);
  }
  if (const absl::Time now = absl::Now(); limiter_ && !limiter_->Allow(client, now)) {
    rejected_.Add({{"api", api_}, {"reason", "rate_limited"}}).Increment();
    const absl::Duration wait = limiter_->WaitFor(client, now);
    return ToGrpcStatus(WithRetryInfo(
        WithErrorInfo(absl::ResourceExhaustedError(absl::StrCat(
                          "rate limit: client ", client, " is over its request rate; retry in ",
                          absl::FormatDuration(absl::Ceil(wait, absl::Milliseconds(1))))),
                      "RATE_LIMITED", {{"client", client}}),
        wait));
  }
  return grpc::Status::OK;
}

grpc::Status Admit(AccessGate* gate, const grpc::ServerContext& context) {
  return gate != nullptr ? gate->Admit(context) : grpc::Status::OK;
}

absl::StatusOr<std::unique_ptr<AccessGate>> MakeAccessGate(const AccessConfig& config,
                                                           const std::string& api,
                                                           bool* reflection) {
  absl::StatusOr<std::unique_ptr<AccessGate>> gate =
      AccessGate::Create(config, *MetricsRegistry(), api);
  if (!gate.ok()) log::Error("access control", {{"error", gate.status()}});
  *reflection = ServeReflection(config, *reflection);
  return gate;
}

}  // namespace losae::runtime
