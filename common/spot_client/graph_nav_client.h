// GraphNav: navigate to a waypoint (the short-lived command renewed as BD's client does),
// localization, and the map. Internal to common/spot_client.
#ifndef LOSAE_COMMON_SPOT_CLIENT_GRAPH_NAV_CLIENT_H_
#define LOSAE_COMMON_SPOT_CLIENT_GRAPH_NAV_CLIENT_H_

#include <functional>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/geometry/se3.h"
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
  struct Localization {
    std::string waypoint_id;  // empty when not localized
    std::optional<geometry::Se3> seed_T_body;
    // Odometry at the same instant (robot_kinematics), so the two frames can be related.
    std::optional<geometry::Se3> odom_T_body;
  };
  absl::StatusOr<Localization> GetLocalization();
  // Localizes at the nearest fiducial, tied to odometry's `odom_T_body` of now, unless GraphNav
  // already knows where the robot is.
  absl::Status EnsureLocalized(const geometry::Se3& odom_T_body);
  absl::StatusOr<RobotMap> DownloadMap();

 private:
  SpotConnection* connection_;
  LeaseClient* lease_;
  TimeSyncClient* time_;
};

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_GRAPH_NAV_CLIENT_H_
