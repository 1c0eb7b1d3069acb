// The Spot estop client (SPOT_API.md §8): reads the robot's estop state and, in the orchestrator's
// own mode, is one of the robot's estop endpoints — it replaces the robot's estop configuration
// with this one endpoint, registers, and checks in every timeout / 3 on its own thread, as BD's
// EstopEndpoint.force_simple_setup() and EstopKeepAlive do. When the check-ins stop (this process
// dies, the radio link drops) the robot cuts its motors at the endpoint's timeout: that is the
// point of an estop. Internal to common/spot_client.
#ifndef LOSAE_COMMON_SPOT_CLIENT_ESTOP_CLIENT_H_
#define LOSAE_COMMON_SPOT_CLIENT_ESTOP_CLIENT_H_

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "bosdyn/api/estop.pb.h"
#include "common/spot_client/robot.h"
#include "common/spot_client/spot_connection.h"

namespace losae::spot {

class EstopClient {
 public:
  explicit EstopClient(SpotConnection* connection) : connection_(connection) {}
  ~EstopClient() { StopKeepAlive(); }

  // The robot's estop: its system stop level and why; and, when this client is an endpoint, how
  // its keep-alive goes.
  absl::StatusOr<EstopState> State();
  // OK when no estop is engaged; a kEstopped error naming the stop level and why otherwise.
  absl::Status CheckNotStopped();

  // Becomes the robot's estop endpoint and keeps it alive. An endpoint of this client that the
  // robot still knows is kept (a second Connect on a running robot); otherwise the configuration
  // is replaced, which the robot refuses while its motors are on: it waits up to
  // `command_timeout` for them to stop (a previous endpoint's timeout cuts them).
  absl::Status BecomeEndpoint();
  void StopKeepAlive() {
    keep_alive_.Stop();
    std::lock_guard<std::mutex> lock(mu_);
    keeping_alive_ = false;
  }

 private:
  // One check-in at `level`, answering the last challenge.
  absl::StatusOr<bosdyn::api::EstopCheckInResponse::Status> CheckIn(
      bosdyn::api::EstopStopLevel level);
  absl::Status ReplaceConfiguration();
  void KeepAliveOnce();

  SpotConnection* connection_;
  std::mutex mu_;
  bosdyn::api::EstopEndpoint endpoint_;  // unique_id empty until registered
  uint64_t challenge_ = 0;
  std::optional<absl::Time> last_check_in_;
  std::string keep_alive_problem_;
  bool keeping_alive_ = false;
  PeriodicTask keep_alive_;
};

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_ESTOP_CLIENT_H_
