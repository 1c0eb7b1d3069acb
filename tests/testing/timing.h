// Time bounds in tests, for builds that run slower by design: sanitized code runs 2-5 times slower
// (ASan, TSan), so a bound a plain build meets with room to spare is widened there instead of the
// test being retried until it passes. Plain builds keep the bound as written.
#ifndef LOSAE_TESTS_TESTING_TIMING_H_
#define LOSAE_TESTS_TESTING_TIMING_H_

#include "absl/time/time.h"

namespace losae::testing {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr int kSanitizerSlowdown = 4;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr int kSanitizerSlowdown = 4;
#else
inline constexpr int kSanitizerSlowdown = 1;
#endif
#else
inline constexpr int kSanitizerSlowdown = 1;
#endif

// `bound` in a plain build; kSanitizerSlowdown times it under a sanitizer.
inline absl::Duration Bound(absl::Duration bound) { return bound * kSanitizerSlowdown; }

}  // namespace losae::testing

#endif  // LOSAE_TESTS_TESTING_TIMING_H_
