#include "tests/testing/http_get.h"

#include <curl/curl.h>

#include "absl/strings/str_cat.h"

namespace losae::testing {
namespace {

size_t Append(char* data, size_t size, size_t count, void* out) {
  static_cast<std::string*>(out)->append(data, size * count);
  return size * count;
}

absl::StatusOr<std::string> Perform(const std::string& url, const std::string* post_body,
                                    long timeout_ms) {
  CURL* curl = curl_easy_init();
  if (curl == nullptr) return absl::InternalError("curl_easy_init failed");
  std::string body;
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, Append);
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &body);
  curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, timeout_ms);
  curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);
  curl_slist* headers = nullptr;
  if (post_body != nullptr) {
    headers = curl_slist_append(headers, "Content-Type: application/json");
    curl_easy_setopt(curl, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(curl, CURLOPT_POSTFIELDS, post_body->c_str());
  }
  const CURLcode code = curl_easy_perform(curl);
  curl_slist_free_all(headers);
  long http_status = 0;
  curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &http_status);
  curl_easy_cleanup(curl);
  if (code != CURLE_OK) {
    return absl::UnavailableError(absl::StrCat("GET ", url, ": ", curl_easy_strerror(code)));
  }
  if (http_status != 200) {
    return absl::UnavailableError(absl::StrCat("GET ", url, ": HTTP ", http_status));
  }
  return body;
}

}  // namespace

absl::StatusOr<std::string> HttpGet(const std::string& url, long timeout_ms) {
  return Perform(url, nullptr, timeout_ms);
}

absl::StatusOr<std::string> HttpPost(const std::string& url, const std::string& body,
                                     long timeout_ms) {
  return Perform(url, &body, timeout_ms);
}

}  // namespace losae::testing
