#ifndef LOSAE_TESTS_TESTING_HTTP_GET_H_
#define LOSAE_TESTS_TESTING_HTTP_GET_H_

#include <string>

#include "absl/status/statusor.h"

namespace losae::testing {

// GET url with libcurl; the body when the status is 200.
absl::StatusOr<std::string> HttpGet(const std::string& url, long timeout_ms = 5000);

}  // namespace losae::testing

#endif  // LOSAE_TESTS_TESTING_HTTP_GET_H_
