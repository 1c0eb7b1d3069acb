#include "common/security/access.h"

#include <cstdio>
#include <fstream>
#include <string>

#include "absl/time/time.h"
#include "gtest/gtest.h"

namespace losae::security {
namespace {

TEST(ConstantTimeEquals, ComparesWholeStrings) {
  EXPECT_TRUE(ConstantTimeEquals("", ""));
  EXPECT_TRUE(ConstantTimeEquals("abcdef", "abcdef"));
  EXPECT_FALSE(ConstantTimeEquals("abcdef", "abcdeg"));
  EXPECT_FALSE(ConstantTimeEquals("abcdef", "abcde"));  // a prefix is not a match
  EXPECT_FALSE(ConstantTimeEquals("abcde", "abcdef"));
  EXPECT_FALSE(ConstantTimeEquals(std::string("ab\0c", 4), "ab"));
}

constexpr char kTokens[] =
    "# ops tokens\n"
    "tablet: 0123456789abcdef0123\n"
    "\n"
    "ops-script:fedcba9876543210fedc\n"
    "   plainplainplainplain   \n";

TEST(TokenAuthenticator, NamesTheClientOfAValidToken) {
  absl::StatusOr<TokenAuthenticator> auth = TokenAuthenticator::FromText(kTokens);
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_EQ(auth->size(), 3u);
  EXPECT_EQ(*auth->Authenticate("Bearer 0123456789abcdef0123"), "tablet");
  EXPECT_EQ(*auth->Authenticate("bearer fedcba9876543210fedc"), "ops-script");
  EXPECT_EQ(*auth->Authenticate("Bearer plainplainplainplain"), "token-3");
}

TEST(TokenAuthenticator, RefusesWithoutEchoingTheToken) {
  TokenAuthenticator auth = *TokenAuthenticator::FromText(kTokens);
  for (const char* header : {"", "Bearer ", "Basic 0123456789abcdef0123", "0123456789abcdef0123",
                             "Bearer 0123456789abcdef012", "Bearer 0123456789abcdef01234",
                             "Bearer wrong-token-wrong-token"}) {
    absl::StatusOr<std::string> name = auth.Authenticate(header);
    ASSERT_FALSE(name.ok()) << header;
    EXPECT_EQ(name.status().code(), absl::StatusCode::kUnauthenticated) << header;
    EXPECT_EQ(name.status().message().find("0123456789"), absl::string_view::npos);
    EXPECT_EQ(name.status().message().find("wrong-token"), absl::string_view::npos);
  }
  EXPECT_NE(auth.Authenticate("").status().message().find("authorization"),
            absl::string_view::npos);
}

TEST(TokenAuthenticator, RejectsABadFileNamingTheLine) {
  auto error = [](const char* text) {
    absl::StatusOr<TokenAuthenticator> auth = TokenAuthenticator::FromText(text);
    EXPECT_FALSE(auth.ok()) << text;
    EXPECT_EQ(auth.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(auth.status().message());
  };
  EXPECT_EQ(error("# only a comment\n"), "no tokens");
  EXPECT_NE(error("a: short\n").find("line 1 (a): a token needs at least 16 characters"),
            std::string::npos);
  EXPECT_NE(error("a: 0123456789abcdef\na: fedcba9876543210\n").find("line 2: client name a"),
            std::string::npos);
  EXPECT_NE(error(": 0123456789abcdef\n").find("empty client name"), std::string::npos);
  // The short token itself is not in the message.
  EXPECT_EQ(error("a: short\n").find("short\n"), std::string::npos);
}

TEST(TokenAuthenticator, ReadsAFile) {
  const std::string path = ::testing::TempDir() + "/tokens-" + std::to_string(getpid());
  std::ofstream(path) << kTokens;
  absl::StatusOr<TokenAuthenticator> auth = TokenAuthenticator::FromFile(path);
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_EQ(auth->size(), 3u);
  std::remove(path.c_str());
  absl::StatusOr<TokenAuthenticator> missing = TokenAuthenticator::FromFile(path);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find(path), absl::string_view::npos);
}

TEST(RateLimiter, AllowsTheBurstThenTheRate) {
  RateLimitConfig config;
  config.requests_per_second = 2;
  config.burst = 3;
  RateLimiter limiter(config);
  const absl::Time t0 = absl::FromUnixSeconds(1000);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(limiter.Allow("a", t0)) << i;
  EXPECT_FALSE(limiter.Allow("a", t0));
  // What a refused caller is told to wait: half a second for a token at 2 a second.
  EXPECT_EQ(limiter.WaitFor("a", t0), absl::Milliseconds(500));
  const absl::Duration later_wait = limiter.WaitFor("a", t0 + absl::Milliseconds(300));
  EXPECT_NEAR(absl::ToDoubleMilliseconds(later_wait), 200, 1e-6);  // 0.6 of a token there
  EXPECT_EQ(limiter.WaitFor("unknown", t0), absl::ZeroDuration());
  EXPECT_FALSE(limiter.Allow("a", t0 + absl::Milliseconds(400)));  // 0.8 of a token
  EXPECT_TRUE(limiter.Allow("a", t0 + absl::Milliseconds(500)));
  EXPECT_FALSE(limiter.Allow("a", t0 + absl::Milliseconds(500)));
  // Another client has its own bucket.
  EXPECT_TRUE(limiter.Allow("b", t0 + absl::Milliseconds(500)));
  // Refill stops at the burst.
  const absl::Time later = t0 + absl::Seconds(60);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(limiter.Allow("a", later)) << i;
  EXPECT_FALSE(limiter.Allow("a", later));
  // A clock that steps back does not mint tokens.
  EXPECT_FALSE(limiter.Allow("a", later - absl::Seconds(30)));
}

TEST(RateLimiter, ForgetsIdleClientsButNotBusyOnes) {
  RateLimitConfig config;
  config.requests_per_second = 1;
  config.burst = 1;
  config.max_clients = 2;
  RateLimiter limiter(config);
  const absl::Time t0 = absl::FromUnixSeconds(1000);
  EXPECT_TRUE(limiter.Allow("a", t0));
  EXPECT_TRUE(limiter.Allow("b", t0));
  // Both buckets are empty: a third client is refused rather than resetting someone's limit.
  EXPECT_FALSE(limiter.Allow("c", t0));
  EXPECT_FALSE(limiter.Allow("a", t0));
  // Once they have refilled, they are forgotten and make room.
  EXPECT_TRUE(limiter.Allow("c", t0 + absl::Seconds(2)));
}

TEST(RateLimitConfig, Validates) {
  RateLimitConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.requests_per_second = 0;
  EXPECT_FALSE(config.Validate().ok());
  config.requests_per_second = 1;
  config.burst = 0.5;
  EXPECT_FALSE(config.Validate().ok());
}

}  // namespace
}  // namespace losae::security

namespace losae::security {
namespace {

TEST(LoginThrottleTest, AKnownClientIsNotLockedOutByWrongTokensFromItsHost) {
  LoginThrottle throttle({{1, 10}, {1, 10}, absl::Hours(1)});
  const absl::Time start = absl::FromUnixSeconds(1000);
  const std::string host = "ipv4:10.0.0.7";
  ASSERT_FALSE(throttle.Refuses(host, "Bearer right", std::string("tablet"), start));
  throttle.Succeeded("tablet", start);
  int tablet_ok = 0, tablet_calls = 0, guesses_checked = 0;
  // Ten seconds: a wrong token every 100 ms, the tablet every 500 ms, from the same host.
  for (int tick = 1; tick <= 100; ++tick) {
    const absl::Time now = start + absl::Milliseconds(100 * tick);
    const std::string guess = "Bearer guess-" + std::to_string(tick);
    if (!throttle.Refuses(host, guess, std::nullopt, now)) {
      ++guesses_checked;
      throttle.Failed(host, guess, now);
    }
    if (tick % 5 == 0) {
      ++tablet_calls;
      if (!throttle.Refuses(host, "Bearer right", std::string("tablet"), now)) ++tablet_ok;
    }
  }
  EXPECT_EQ(tablet_ok, tablet_calls);
  // The burst, then one a second: the guesser is held to the failure rate.
  EXPECT_LE(guesses_checked, 10 + 10 + 1);
  // A valid token not seen before from the throttled host reads as one more guess.
  const absl::Time end = start + absl::Seconds(10);
  EXPECT_TRUE(throttle.Refuses(host, "Bearer other", std::string("ops"), end));
  // From another host it is let through; and the known client is forgotten after the window.
  EXPECT_FALSE(throttle.Refuses("ipv4:10.0.0.8", "Bearer other", std::string("ops"), end));
  const absl::Time later = end + absl::Hours(2);
  for (int i = 0; i < 11; ++i) throttle.Failed(host, "Bearer guess-later-" + std::to_string(i), later);
  EXPECT_TRUE(throttle.Refuses(host, "Bearer right", std::string("tablet"), later));
}

TEST(LoginThrottleTest, OneWrongTokenSentFromManyHostsIsThrottledToo) {
  LoginThrottle throttle({{1, 10}, {1, 3}, absl::Hours(1)});
  const absl::Time now = absl::FromUnixSeconds(1000);
  for (int i = 0; i < 3; ++i) {
    const std::string host = "ipv4:10.0.1." + std::to_string(i);
    ASSERT_FALSE(throttle.Refuses(host, "Bearer stale", std::nullopt, now));
    throttle.Failed(host, "Bearer stale", now);
  }
  EXPECT_TRUE(throttle.Refuses("ipv4:10.0.1.9", "Bearer stale", std::nullopt, now));
  EXPECT_FALSE(throttle.Refuses("ipv4:10.0.1.9", "Bearer fresh-guess", std::nullopt, now));
  LoginThrottleConfig bad;
  bad.known_client_window = -absl::Seconds(1);
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace losae::security
