#include "common/spot_client/graph_nav_client.h"

#include <cmath>

#include "bosdyn/api/graph_nav/graph_nav.grpc.pb.h"
#include "common/spot_client/pose_proto.h"
#include "common/spot_client/responses.h"

namespace losae::spot {

namespace gn = bosdyn::api::graph_nav;
using geometry::Se3;

absl::Status GraphNavClient::NavigateTo(
    const std::string& waypoint_id,
    const std::function<void(const NavigationProgress&)>& progress) {
  if (absl::Status lost = lease_->Problem(); !lost.ok()) return lost;
  const RobotConfig& config = connection_->config();
  const absl::Time deadline = absl::Now() + config.navigate_timeout;
  uint32_t command_id = 0;
  absl::Time next_send = absl::InfinitePast();
  while (absl::Now() < deadline) {
    // As BD's own client does: renew the short-lived command every 0.5 s, so the robot stops
    // soon if this client dies.
    if (absl::Now() >= next_send) {
      gn::NavigateToRequest request;
      *request.add_leases() = lease_->Lease();
      request.set_destination_waypoint_id(waypoint_id);
      *request.mutable_end_time() = time_->RobotTime(absl::Now() + absl::Seconds(2));
      request.set_clock_identifier(time_->ClockIdentifier());
      request.set_command_id(command_id);
      gn::NavigateToResponse response;
      if (absl::Status status =
              connection_->Call("graph-nav-service", &gn::GraphNavService::Stub::NavigateTo,
                                "NavigateTo", request, &response);
          !status.ok()) {
        return status;
      }
      for (const bosdyn::api::LeaseUseResult& result : response.lease_use_results()) {
        if (absl::Status lease = lease_->CheckUse(result); !lease.ok()) return lease;
      }
      if (command_id != 0 &&
          response.status() == gn::NavigateToResponse::STATUS_UNRECOGNIZED_COMMAND) {
        // The command ended between two polls (arrived, stuck, estopped, timed out): its
        // feedback says how; no renewal after that.
        next_send = absl::InfiniteFuture();
      } else {
        if (absl::Status status = FromNavigateTo(response.status(), waypoint_id); !status.ok())
          return status;
        command_id = response.command_id();
        next_send = absl::Now() + absl::Milliseconds(500);
      }
    }
    gn::NavigationFeedbackRequest request;
    request.set_command_id(command_id);
    gn::NavigationFeedbackResponse feedback;
    if (absl::Status status =
            connection_->Call("graph-nav-service", &gn::GraphNavService::Stub::NavigationFeedback,
                              "NavigationFeedback", request, &feedback);
        !status.ok()) {
      return status;
    }
    if (progress) {
      NavigationProgress p;
      p.remaining_m = feedback.remaining_route_length();
      p.remaining_route.assign(feedback.remaining_route().waypoint_id().begin(),
                               feedback.remaining_route().waypoint_id().end());
      progress(p);
    }
    if (std::optional<absl::Status> done = FromNavigationFeedback(feedback.status(), waypoint_id))
      return *done;
    absl::SleepFor(config.poll_period);
  }
  return MakeRobotError(RobotError::kTimeout,
                        absl::StrCat("navigation to ", waypoint_id, " timed out"));
}

absl::StatusOr<GraphNavClient::Localization> GraphNavClient::GetLocalization() {
  gn::GetLocalizationStateResponse state;
  if (absl::Status status =
          connection_->Call("graph-nav-service", &gn::GraphNavService::Stub::GetLocalizationState,
                            "GetLocalizationState", gn::GetLocalizationStateRequest(), &state);
      !status.ok()) {
    return status;
  }
  Localization localization;
  localization.waypoint_id = state.localization().waypoint_id();
  if (state.localization().has_seed_tform_body())
    localization.seed_T_body = PoseFromProto(state.localization().seed_tform_body());
  if (absl::StatusOr<Se3> odom_T_body =
          FrameTreeTransform(state.robot_kinematics().transforms_snapshot(), "odom", "body");
      odom_T_body.ok()) {
    localization.odom_T_body = *odom_T_body;
  }
  return localization;
}

absl::Status GraphNavClient::EnsureLocalized(const Se3& odom_T_body) {
  absl::StatusOr<Localization> here = GetLocalization();
  if (!here.ok()) return here.status();
  if (!here->waypoint_id.empty()) return absl::OkStatus();
  gn::SetLocalizationRequest request;
  request.set_fiducial_init(gn::SetLocalizationRequest::FIDUCIAL_INIT_NEAREST);
  PoseToProto(odom_T_body, request.mutable_ko_tform_body());
  gn::SetLocalizationResponse response;
  if (absl::Status status =
          connection_->Call("graph-nav-service", &gn::GraphNavService::Stub::SetLocalization,
                            "SetLocalization", request, &response);
      !status.ok()) {
    return status;
  }
  absl::Status status = FromSetLocalization(response.status());
  if (!status.ok() && !response.error_report().empty())
    return MakeRobotError(*RobotErrorOf(status),
                          absl::StrCat(status.message(), ": ", response.error_report()));
  return status;
}

absl::StatusOr<RobotMap> GraphNavClient::DownloadMap() {
  gn::DownloadGraphResponse response;
  if (absl::Status status =
          connection_->Call("graph-nav-service", &gn::GraphNavService::Stub::DownloadGraph,
                            "DownloadGraph", gn::DownloadGraphRequest(), &response);
      !status.ok()) {
    return status;
  }
  return MapFromGraph(response.graph());
}

}  // namespace losae::spot
