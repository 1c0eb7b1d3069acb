#include "services/orchestrator/core/episode_listing.h"

#include <algorithm>
#include <mutex>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "common/runtime/grpc_status.h"
#include "google/protobuf/util/time_util.h"
#include "services/orchestrator/core/page_token.h"
#include "services/orchestrator/core/proto_time.h"

namespace losae::orchestrator {
namespace {

using google::protobuf::util::TimeUtil;

// A library's INVALID_ARGUMENT about a request field, with a BadRequest naming that field.
absl::Status OfField(const absl::Status& status, absl::string_view field) {
  if (status.code() != absl::StatusCode::kInvalidArgument) return status;
  return runtime::WithFieldViolation(status, field, status.message());
}

}  // namespace

absl::Status EpisodeLookupError(const absl::Status& status, const std::string& episode_id) {
  if (status.code() != absl::StatusCode::kNotFound) return status;
  return runtime::WithResourceInfo(status, "losae.v1.Episode", episode_id);
}

std::string NewId(const char* prefix) {
  static std::mt19937_64 rng(std::random_device{}());
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  return absl::StrFormat("%s-%s-%04x", prefix,
                         absl::FormatTime("%Y%m%d-%H%M%S", absl::Now(), absl::UTCTimeZone()),
                         static_cast<unsigned>(rng() & 0xffff));
}

absl::StatusOr<v1::ListEpisodesResponse> ListEpisodesPage(EpisodeStore& store,
                                                          const v1::ListEpisodesRequest& request) {
  v1::ListEpisodesResponse response;
  if (request.limit() < 0)
    return runtime::InvalidField("limit", "limit must not be negative");
  absl::StatusOr<int> size =
      PageSize(request.page_size(), request.limit() == 0 ? 50 : std::min(request.limit(), 1000));
  if (!size.ok()) return OfField(size.status(), "page_size");
  EpisodeStore::Query query;
  query.state = request.state();
  // A NUL ends a string in the stores' engines (PostgreSQL refuses it outright).
  if (request.target_label().find('\0') != std::string::npos)
    return runtime::InvalidField("target_label", "target_label must not contain a NUL character");
  query.target = request.target_label();
  for (const auto& [field, time] :
       {std::pair<const char*, const google::protobuf::Timestamp*>{"started_after",
                                                                   &request.started_after()},
        {"started_before", &request.started_before()}}) {
    if (absl::Status valid = CheckTimestamp(*time, field); !valid.ok())
      return OfField(valid, field);
  }
  if (request.has_started_after()) {
    query.started_after = TimeUtil::TimestampToMicroseconds(request.started_after()) / 1e6;
  }
  if (request.has_started_before()) {
    query.started_before = TimeUtil::TimestampToMicroseconds(request.started_before()) / 1e6;
  }
  if (query.started_after >= query.started_before) {
    return runtime::InvalidField("started_after", "started_after must be before started_before");
  }
  const std::string fingerprint =
      FilterFingerprint(absl::StrCat("episodes|", query.state, "|", query.target, "|",
                                     absl::StrFormat("%.17g", query.started_after), "|",
                                     absl::StrFormat("%.17g", query.started_before)));
  if (!request.page_token().empty()) {
    absl::StatusOr<PagePosition> after = DecodePageToken(request.page_token(), fingerprint);
    if (!after.ok()) return OfField(after.status(), "page_token");
    query.after_set = true;
    query.after_started = after->started;
    query.after_id = after->id;
  }
  // One more than the page: whether there is a next page.
  query.limit = *size + 1;
  absl::StatusOr<std::vector<v1::Episode>> episodes = store.List(query);
  if (!episodes.ok()) return episodes.status();
  const bool more = static_cast<int>(episodes->size()) > *size;
  if (more) episodes->resize(static_cast<size_t>(*size));
  for (v1::Episode& e : *episodes) *response.add_episodes() = std::move(e);
  if (more) {
    const v1::Episode& last = response.episodes(response.episodes_size() - 1);
    response.set_next_page_token(
        EncodePageToken({StartedSeconds(last), last.id(), 0}, fingerprint));
  }
  return response;
}

}  // namespace losae::orchestrator
