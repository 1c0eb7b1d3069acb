#include "common/security/access.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/hashing/fnv1a.h"

namespace losae::security {

bool ConstantTimeEquals(absl::string_view a, absl::string_view b) {
  // Every byte of the longer string is visited whatever the contents, so the time says nothing
  // about how long a prefix matched.
  const size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= x ^ y;
  }
  return diff == 0;
}

absl::StatusOr<TokenAuthenticator> TokenAuthenticator::FromFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read the tokens file ", path));
  std::stringstream text;
  text << in.rdbuf();
  absl::StatusOr<TokenAuthenticator> auth = FromText(text.str());
  if (!auth.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("tokens file ", path, ": ", auth.status().message()));
  }
  return auth;
}

absl::StatusOr<TokenAuthenticator> TokenAuthenticator::FromText(absl::string_view text) {
  TokenAuthenticator auth;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    line = absl::StripAsciiWhitespace(line);
    if (line.empty() || absl::StartsWith(line, "#")) continue;
    Client client;
    const size_t colon = line.find(':');
    if (colon == absl::string_view::npos) {
      client.name = absl::StrCat("token-", auth.clients_.size() + 1);
      client.token = std::string(line);
    } else {
      client.name = std::string(absl::StripAsciiWhitespace(line.substr(0, colon)));
      client.token = std::string(absl::StripAsciiWhitespace(line.substr(colon + 1)));
    }
    if (client.name.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("line ", line_number, ": empty client name"));
    }
    if (client.token.size() < 16) {
      return absl::InvalidArgumentError(absl::StrCat("line ", line_number, " (", client.name,
                                                     "): a token needs at least 16 characters"));
    }
    for (const Client& other : auth.clients_) {
      if (other.name == client.name) {
        return absl::InvalidArgumentError(
            absl::StrCat("line ", line_number, ": client name ", client.name, " given twice"));
      }
    }
    auth.clients_.push_back(std::move(client));
  }
  if (auth.clients_.empty()) return absl::InvalidArgumentError("no tokens");
  return auth;
}

absl::StatusOr<std::string> TokenAuthenticator::Authenticate(
    absl::string_view authorization) const {
  if (authorization.empty()) {
    return absl::UnauthenticatedError("missing \"authorization: Bearer <token>\" metadata");
  }
  constexpr absl::string_view kScheme = "bearer ";
  if (authorization.size() <= kScheme.size() ||
      !absl::EqualsIgnoreCase(authorization.substr(0, kScheme.size()), kScheme)) {
    return absl::UnauthenticatedError("the authorization metadata must be \"Bearer <token>\"");
  }
  const absl::string_view token = absl::StripAsciiWhitespace(authorization.substr(kScheme.size()));
  // Compared against every token, matched or not, so the time does not say which one was close.
  const Client* match = nullptr;
  for (const Client& client : clients_) {
    if (ConstantTimeEquals(token, client.token) && match == nullptr) match = &client;
  }
  if (match == nullptr) return absl::UnauthenticatedError("invalid token");
  return match->name;
}

absl::Status RateLimitConfig::Validate() const {
  if (!(requests_per_second > 0))
    return absl::InvalidArgumentError("rate limit: requests_per_second must be > 0");
  if (!(burst >= 1)) return absl::InvalidArgumentError("rate limit: burst must be >= 1");
  if (max_clients < 1) return absl::InvalidArgumentError("rate limit: max_clients must be >= 1");
  return absl::OkStatus();
}

double RateLimiter::TokensAt(const Bucket& bucket, absl::Time now) const {
  // A clock that steps back mints nothing.
  const double elapsed = std::max(0.0, absl::ToDoubleSeconds(now - bucket.updated));
  return std::min(config_.burst, bucket.tokens + elapsed * config_.requests_per_second);
}

bool RateLimiter::Allow(const std::string& client, absl::Time now) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = buckets_.find(client);
  if (it == buckets_.end()) {
    if (buckets_.size() >= config_.max_clients) {
      // Forget the buckets that have refilled: they would allow exactly what a new one does.
      for (auto b = buckets_.begin(); b != buckets_.end();) {
        b = TokensAt(b->second, now) >= config_.burst ? buckets_.erase(b) : std::next(b);
      }
      if (buckets_.size() >= config_.max_clients) return false;  // a flood of distinct clients
    }
    it = buckets_.emplace(client, Bucket{config_.burst, now}).first;
  }
  Bucket& bucket = it->second;
  bucket.tokens = TokensAt(bucket, now);
  bucket.updated = std::max(bucket.updated, now);
  if (bucket.tokens < 1) return false;
  bucket.tokens -= 1;
  return true;
}

bool RateLimiter::HasCapacity(const std::string& client, absl::Time now) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = buckets_.find(client);
  return it == buckets_.end() || TokensAt(it->second, now) >= 1;
}

absl::Duration RateLimiter::WaitFor(const std::string& client, absl::Time now) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = buckets_.find(client);
  if (it == buckets_.end()) return absl::ZeroDuration();
  const double missing = 1 - TokensAt(it->second, now);
  if (missing <= 0) return absl::ZeroDuration();
  return absl::Seconds(missing / config_.requests_per_second);
}

absl::Status LoginThrottleConfig::Validate() const {
  if (absl::Status s = per_address.Validate(); !s.ok())
    return absl::InvalidArgumentError(absl::StrCat("per-host auth failure limit: ", s.message()));
  if (absl::Status s = per_credential.Validate(); !s.ok())
    return absl::InvalidArgumentError(
        absl::StrCat("per-credential auth failure limit: ", s.message()));
  if (known_client_window < absl::ZeroDuration())
    return absl::InvalidArgumentError("known_client_window must not be negative");
  return absl::OkStatus();
}

LoginThrottle::LoginThrottle(LoginThrottleConfig config)
    : config_(config), per_address_(config.per_address), per_credential_(config.per_credential) {}

std::string LoginThrottle::CredentialKey(absl::string_view credential) {
  // The bucket's key, not the credential: wrong tokens are not kept in memory as they came.
  return absl::StrCat("credential:", absl::Hex(hashing::Fnv1a(credential)));
}

bool LoginThrottle::Refuses(const std::string& address, absl::string_view credential,
                            const std::optional<std::string>& client, absl::Time now) {
  if (client.has_value()) {
    std::lock_guard<std::mutex> lock(mu_);
    auto known = known_.find(*client);
    if (known != known_.end() && now - known->second <= config_.known_client_window) return false;
  }
  return !per_address_.HasCapacity(address, now) ||
         !per_credential_.HasCapacity(CredentialKey(credential), now);
}

absl::Duration LoginThrottle::WaitFor(const std::string& address, absl::string_view credential,
                                      absl::Time now) {
  return std::max(per_address_.WaitFor(address, now),
                  per_credential_.WaitFor(CredentialKey(credential), now));
}

void LoginThrottle::Failed(const std::string& address, absl::string_view credential,
                           absl::Time now) {
  (void)per_address_.Allow(address, now);
  (void)per_credential_.Allow(CredentialKey(credential), now);
}

void LoginThrottle::Succeeded(const std::string& client, absl::Time now) {
  std::lock_guard<std::mutex> lock(mu_);
  known_[client] = now;  // one entry per configured client: the tokens file bounds the map
}

}  // namespace losae::security
