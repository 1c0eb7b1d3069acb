#include "common/spot_client/robot_error.h"

#include <string>

#include "absl/strings/cord.h"

namespace losae::spot {
namespace {

constexpr absl::string_view kPayloadUrl = "type.googleapis.com/losae.spot.RobotError";

struct KindInfo {
  RobotError kind;
  absl::string_view name;
  absl::StatusCode code;
};

constexpr KindInfo kKinds[] = {
    {RobotError::kEstopped, "estopped", absl::StatusCode::kFailedPrecondition},
    {RobotError::kLeaseLost, "lease_lost", absl::StatusCode::kAborted},
    {RobotError::kNotPowered, "not_powered", absl::StatusCode::kFailedPrecondition},
    {RobotError::kImpaired, "impaired", absl::StatusCode::kAborted},
    {RobotError::kNotLocalized, "not_localized", absl::StatusCode::kFailedPrecondition},
    {RobotError::kNoRoute, "no_route", absl::StatusCode::kNotFound},
    {RobotError::kStuck, "stuck", absl::StatusCode::kAborted},
    {RobotError::kExpired, "expired", absl::StatusCode::kDeadlineExceeded},
    {RobotError::kNoTimeSync, "no_time_sync", absl::StatusCode::kFailedPrecondition},
    {RobotError::kTimeout, "timeout", absl::StatusCode::kDeadlineExceeded},
    {RobotError::kRejected, "rejected", absl::StatusCode::kFailedPrecondition},
    {RobotError::kFailed, "failed", absl::StatusCode::kAborted},
    {RobotError::kUnavailable, "unavailable", absl::StatusCode::kUnavailable},
    {RobotError::kUnauthenticated, "unauthenticated", absl::StatusCode::kUnauthenticated},
    {RobotError::kInternal, "internal", absl::StatusCode::kInternal},
};

const KindInfo& Info(RobotError kind) {
  for (const KindInfo& info : kKinds) {
    if (info.kind == kind) return info;
  }
  return kKinds[sizeof(kKinds) / sizeof(kKinds[0]) - 1];
}

}  // namespace

absl::string_view RobotErrorName(RobotError kind) { return Info(kind).name; }

absl::Status MakeRobotError(RobotError kind, absl::string_view message) {
  absl::Status status(Info(kind).code, message);
  status.SetPayload(kPayloadUrl, absl::Cord(Info(kind).name));
  return status;
}

std::optional<RobotError> RobotErrorOf(const absl::Status& status) {
  if (status.ok()) return std::nullopt;
  if (auto payload = status.GetPayload(kPayloadUrl); payload.has_value()) {
    const std::string name(*payload);
    for (const KindInfo& info : kKinds) {
      if (info.name == name) return info.kind;
    }
  }
  switch (status.code()) {
    case absl::StatusCode::kUnavailable:
      return RobotError::kUnavailable;
    case absl::StatusCode::kDeadlineExceeded:
      return RobotError::kTimeout;
    case absl::StatusCode::kUnauthenticated:
      return RobotError::kUnauthenticated;
    default:
      return RobotError::kInternal;
  }
}

namespace {
constexpr char kLeaseHolderUrl[] = "losae.spot/lease_holder";
}  // namespace

absl::Status WithLeaseHolder(absl::Status status, absl::string_view holder) {
  if (!status.ok() && !holder.empty()) status.SetPayload(kLeaseHolderUrl, absl::Cord(holder));
  return status;
}

std::optional<std::string> LeaseHolderOf(const absl::Status& status) {
  absl::optional<absl::Cord> holder = status.GetPayload(kLeaseHolderUrl);
  if (!holder.has_value()) return std::nullopt;
  return std::string(*holder);
}

bool StopsAllMotion(RobotError kind) {
  return kind == RobotError::kEstopped || kind == RobotError::kLeaseLost ||
         kind == RobotError::kNotPowered || kind == RobotError::kUnauthenticated;
}

}  // namespace losae::spot
