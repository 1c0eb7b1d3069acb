// GraphNav: navigate to a waypoint (the short-lived command renewed as BD's client does),
// localization, and the map. Internal to common/spot_client.
#ifndef LOSAE_COMMON_SPOT_CLIENT_GRAPH_NAV_CLIENT_H_
#define LOSAE_COMMON_SPOT_CLIENT_GRAPH_NAV_CLIENT_H_

#include <functional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/spot_client/robot.h"
#include "common/spot_client/session_clients.h"
#include "common/spot_client/spot_connection.h"

namespace losae::spot {

class GraphNavClient {
 public:
  GraphNavClient(SpotConnection* connection, LeaseClient* lease, TimeSyncClient* time)
      : connection_(connection), lease_(lease), time_(time) {}

  absl::Status NavigateTo(const std::string& waypoint_id,
                          const std::function<void(const NavigationProgress&)>& progress);
  // The waypoint GraphNav localizes the robot at; empty when it is not localized.
  absl::StatusOr<std::string> LocalizedWaypoint();
  // Localizes at the nearest fiducial unless GraphNav already knows where the robot is.
  absl::Status EnsureLocalized();
  absl::StatusOr<RobotMap> DownloadMap();

 private:
  SpotConnection* connection_;
  LeaseClient* lease_;
  TimeSyncClient* time_;
};

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_GRAPH_NAV_CLIENT_H_
