// The current time as a protobuf Timestamp, to the microsecond: protobuf 3.21's
// TimeUtil::GetCurrentTime() has whole seconds only (time(nullptr)), too coarse for events that
// come several a second.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_PROTO_TIME_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_PROTO_TIME_H_

#include <cstdint>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "google/protobuf/timestamp.pb.h"
#include "google/protobuf/util/time_util.h"

namespace losae::orchestrator {

inline google::protobuf::Timestamp TimestampOf(absl::Time t) {
  return google::protobuf::util::TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(t));
}

inline google::protobuf::Timestamp NowTimestamp() { return TimestampOf(absl::Now()); }

// INVALID_ARGUMENT naming `field` unless `t` is a Timestamp as google.protobuf defines it: seconds
// within 0001-01-01..9999-12-31, nanos within 0..999,999,999 (TimeUtil would quietly normalise
// nanos out of range into a different instant).
inline absl::Status CheckTimestamp(const google::protobuf::Timestamp& t, absl::string_view field) {
  constexpr int64_t kMinSeconds = -62135596800, kMaxSeconds = 253402300799;
  if (t.nanos() < 0 || t.nanos() > 999999999) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".nanos must be within 0..999999999, got ",
                                                   t.nanos()));
  }
  if (t.seconds() < kMinSeconds || t.seconds() > kMaxSeconds) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ".seconds must be within ", kMinSeconds, "..", kMaxSeconds,
        " (years 1..9999), got ", t.seconds()));
  }
  return absl::OkStatus();
}

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_PROTO_TIME_H_
