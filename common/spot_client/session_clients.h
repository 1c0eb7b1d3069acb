// The Spot clients that keep a session alive: auth (token and its refresh), time sync (the robot's
// clock and its resync), lease (acquire, keep-alive, return). One class per Spot service, as BD's
// SDK splits them; each runs its own background refresh. Internal to common/spot_client.
#ifndef LOSAE_COMMON_SPOT_CLIENT_SESSION_CLIENTS_H_
#define LOSAE_COMMON_SPOT_CLIENT_SESSION_CLIENTS_H_

#include <mutex>
#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "bosdyn/api/lease.pb.h"
#include "common/spot_client/spot_connection.h"
#include "google/protobuf/timestamp.pb.h"

namespace losae::spot {

class AuthClient {
 public:
  explicit AuthClient(SpotConnection* connection) : connection_(connection) {}
  // With the configured username and password; the token goes to the connection.
  absl::Status Authenticate() { return GetToken(false); }
  // Re-mints the token every token_refresh_period.
  void StartRefreshing();
  void StopRefreshing() { refresh_.Stop(); }

 private:
  absl::Status GetToken(bool refresh);

  SpotConnection* connection_;
  PeriodicTask refresh_;
};

class TimeSyncClient {
 public:
  explicit TimeSyncClient(SpotConnection* connection) : connection_(connection) {}
  // Runs time-sync rounds until the robot reports a converged estimate.
  absl::Status Sync();
  void StartResyncing();
  void StopResyncing() { resync_.Stop(); }
  // A local time on the robot's clock, for commands' end times.
  google::protobuf::Timestamp RobotTime(absl::Time local);
  std::string ClockIdentifier();

 private:
  SpotConnection* connection_;
  std::mutex mu_;
  std::string clock_identifier_;
  absl::Duration clock_skew_;
  PeriodicTask resync_;
};

class LeaseClient {
 public:
  explicit LeaseClient(SpotConnection* connection) : connection_(connection) {}
  // Acquires the body lease (refused while another client holds it) and keeps it alive.
  absl::Status Acquire();
  // Returns the lease and stops the keep-alive; OK when no lease is held.
  absl::Status Return();
  void StopKeepAlive() { keep_alive_.Stop(); }

  bosdyn::api::Lease Lease();
  // RetainLease once; a kLeaseLost error (remembered as the problem) when it is no longer ours.
  absl::Status Retain();
  // Checks a command's LeaseUseResult; a rejection is remembered as the lease's problem.
  absl::Status CheckUse(const bosdyn::api::LeaseUseResult& result);
  // OK while the lease is held; otherwise a kLeaseLost error saying why.
  absl::Status Problem();

 private:
  SpotConnection* connection_;
  std::mutex mu_;
  bosdyn::api::Lease lease_;
  bool held_ = false;
  absl::Status problem_ = absl::OkStatus();
  PeriodicTask keep_alive_;
};

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_SESSION_CLIENTS_H_
