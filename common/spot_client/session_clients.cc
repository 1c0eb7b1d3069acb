#include "common/spot_client/session_clients.h"

#include "bosdyn/api/auth.grpc.pb.h"
#include "bosdyn/api/lease.grpc.pb.h"
#include "bosdyn/api/time_sync.grpc.pb.h"
#include "common/logging/log.h"

namespace losae::spot {

namespace api = bosdyn::api;
using google::protobuf::util::TimeUtil;

absl::Status AuthClient::GetToken(bool refresh) {
  const RobotConfig& config = connection_->config();
  api::GetAuthTokenRequest request;
  if (refresh) {
    request.set_token(connection_->Token());
  } else {
    request.set_username(config.username);
    request.set_password(config.password);
  }
  api::GetAuthTokenResponse response;
  if (absl::Status status = connection_->Call("auth", &api::AuthService::Stub::GetAuthToken,
                                              "GetAuthToken", request, &response, false);
      !status.ok()) {
    return status;
  }
  if (response.status() != api::GetAuthTokenResponse::STATUS_OK) {
    // The credentials themselves never appear in the message.
    return MakeRobotError(
        RobotError::kUnauthenticated,
        absl::StrCat("robot authentication failed: ",
                     api::GetAuthTokenResponse::Status_Name(response.status()),
                     refresh ? "" : absl::StrCat(" (user \"", config.username, "\")")));
  }
  connection_->SetToken(response.token());
  return absl::OkStatus();
}

void AuthClient::StartRefreshing() {
  refresh_.Start(connection_->config().token_refresh_period, [this] {
    if (absl::Status status = GetToken(true); !status.ok()) {
      log::Warning("token refresh failed", {{"error", status}});
    }
  });
}

absl::Status TimeSyncClient::Sync() {
  api::TimeSyncUpdateRequest request;
  for (int round = 0; round < 20; ++round) {
    const absl::Time sent = absl::Now();
    api::TimeSyncUpdateResponse response;
    if (absl::Status status =
            connection_->Call("time-sync", &api::TimeSyncService::Stub::TimeSyncUpdate,
                              "TimeSyncUpdate", request, &response);
        !status.ok()) {
      return status;
    }
    const absl::Time received = absl::Now();
    if (response.state().status() == api::TimeSyncState::STATUS_OK) {
      std::lock_guard<std::mutex> lock(mu_);
      clock_identifier_ = response.clock_identifier();
      clock_skew_ = absl::Nanoseconds(
          TimeUtil::DurationToNanoseconds(response.state().best_estimate().clock_skew()));
      return absl::OkStatus();
    }
    request.set_clock_identifier(response.clock_identifier());
    auto* round_trip = request.mutable_previous_round_trip();
    *round_trip->mutable_client_tx() = TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(sent));
    *round_trip->mutable_server_rx() = response.header().request_received_timestamp();
    *round_trip->mutable_server_tx() = response.header().response_timestamp();
    *round_trip->mutable_client_rx() =
        TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(received));
  }
  return MakeRobotError(RobotError::kNoTimeSync, "time sync did not converge");
}

void TimeSyncClient::StartResyncing() {
  resync_.Start(absl::Seconds(60), [this] {
    if (absl::Status status = Sync(); !status.ok()) {
      log::Warning("time resync failed", {{"error", status}});
    }
  });
}

google::protobuf::Timestamp TimeSyncClient::RobotTime(absl::Time local) {
  std::lock_guard<std::mutex> lock(mu_);
  return TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(local + clock_skew_));
}

std::string TimeSyncClient::ClockIdentifier() {
  std::lock_guard<std::mutex> lock(mu_);
  return clock_identifier_;
}

absl::Status LeaseClient::Acquire() {
  keep_alive_.Stop();
  // Still ours (a second Connect): keep it. The robot refuses AcquireLease to its own holder.
  bool held = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    held = held_ && problem_.ok();
  }
  api::Lease lease;
  if (held && Retain().ok()) {
    lease = Lease();
  } else {
    api::AcquireLeaseRequest request;
    request.set_resource("body");
    api::AcquireLeaseResponse response;
    if (absl::Status status = connection_->Call("lease", &api::LeaseService::Stub::AcquireLease,
                                                "AcquireLease", request, &response);
        !status.ok()) {
      return status;
    }
    lease = response.lease();
    // Held under this client's own name: this client before a restart, whose lease has not gone
    // stale yet. Taking it back takes nothing from anyone else.
    if (response.status() == api::AcquireLeaseResponse::STATUS_RESOURCE_ALREADY_CLAIMED &&
        response.lease_owner().client_name() == connection_->config().client_name) {
      api::TakeLeaseRequest take;
      take.set_resource("body");
      api::TakeLeaseResponse taken;
      if (absl::Status status = connection_->Call("lease", &api::LeaseService::Stub::TakeLease,
                                                  "TakeLease", take, &taken);
          !status.ok()) {
        return status;
      }
      if (taken.status() != api::TakeLeaseResponse::STATUS_OK) {
        return MakeRobotError(RobotError::kLeaseLost,
                              absl::StrCat("cannot take back this client's own body lease: ",
                                           api::TakeLeaseResponse::Status_Name(taken.status())));
      }
      lease = taken.lease();
    } else if (absl::Status status = FromAcquireLease(response); !status.ok()) {
      return status;
    }
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    lease_ = lease;
    held_ = true;
    problem_ = absl::OkStatus();
  }
  keep_alive_.Start(connection_->config().lease_retain_period, [this] {
    if (absl::Status status = Retain(); !status.ok() && !IsRobotError(status, RobotError::kLeaseLost))
      log::Warning("lease keep-alive failed", {{"error", status}});
  });
  return absl::OkStatus();
}

absl::Status LeaseClient::Retain() {
  api::RetainLeaseRequest retain;
  *retain.mutable_lease() = Lease();
  api::RetainLeaseResponse retained;
  if (absl::Status status = connection_->Call("lease", &api::LeaseService::Stub::RetainLease,
                                              "RetainLease", retain, &retained);
      !status.ok()) {
    return status;
  }
  return CheckUse(retained.lease_use_result());
}

absl::Status LeaseClient::Return() {
  keep_alive_.Stop();
  api::ReturnLeaseRequest request;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!held_) return absl::OkStatus();
    held_ = false;
    *request.mutable_lease() = lease_;
  }
  api::ReturnLeaseResponse response;
  if (absl::Status status = connection_->Call("lease", &api::LeaseService::Stub::ReturnLease,
                                              "ReturnLease", request, &response);
      !status.ok()) {
    return status;
  }
  if (response.status() != api::ReturnLeaseResponse::STATUS_OK) {
    return MakeRobotError(
        RobotError::kLeaseLost,
        absl::StrCat("ReturnLease: ", api::ReturnLeaseResponse::Status_Name(response.status())));
  }
  return absl::OkStatus();
}

api::Lease LeaseClient::Lease() {
  std::lock_guard<std::mutex> lock(mu_);
  return lease_;
}

absl::Status LeaseClient::CheckUse(const api::LeaseUseResult& result) {
  absl::Status status = FromLeaseUseResult(result);
  if (!status.ok()) {
    std::lock_guard<std::mutex> lock(mu_);
    problem_ = status;
  }
  return status;
}

absl::Status LeaseClient::Problem() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!held_ && problem_.ok()) return MakeRobotError(RobotError::kLeaseLost, "no lease is held");
  return problem_;
}

}  // namespace losae::spot
