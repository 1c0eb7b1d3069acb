#ifndef LOSAE_TESTS_TESTING_HTTP_GET_H_
#define LOSAE_TESTS_TESTING_HTTP_GET_H_

#include <string>

#include "absl/status/statusor.h"

namespace losae::testing {

// GET url with libcurl; the body when the status is 200.
absl::StatusOr<std::string> HttpGet(const std::string& url, long timeout_ms = 5000);
// POST a JSON body; the response body when the status is 200.
absl::StatusOr<std::string> HttpPost(const std::string& url, const std::string& body,
                                     long timeout_ms = 5000);

}  // namespace losae::testing

#endif  // LOSAE_TESTS_TESTING_HTTP_GET_H_
