// The current time as a protobuf Timestamp, to the microsecond: protobuf 3.21's
// TimeUtil::GetCurrentTime() has whole seconds only (time(nullptr)), too coarse for events that
// come several a second.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_PROTO_TIME_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_PROTO_TIME_H_

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "google/protobuf/timestamp.pb.h"
#include "google/protobuf/util/time_util.h"

namespace losae::orchestrator {

inline google::protobuf::Timestamp NowTimestamp() {
  return google::protobuf::util::TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(absl::Now()));
}

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_PROTO_TIME_H_
