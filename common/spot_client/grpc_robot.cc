// The Spot API client: one channel per authority, bearer token, directory, time sync, lease with a
// keep-alive, request headers filled and response headers checked, deadlines on every call
// (SPOT_API.md §17).
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "bosdyn/api/auth.grpc.pb.h"
#include "bosdyn/api/directory.grpc.pb.h"
#include "bosdyn/api/estop.grpc.pb.h"
#include "bosdyn/api/graph_nav/graph_nav.grpc.pb.h"
#include "bosdyn/api/image.grpc.pb.h"
#include "bosdyn/api/lease.grpc.pb.h"
#include "bosdyn/api/manipulation_api.grpc.pb.h"
#include "bosdyn/api/power.grpc.pb.h"
#include "bosdyn/api/robot_command.grpc.pb.h"
#include "bosdyn/api/robot_state.grpc.pb.h"
#include "bosdyn/api/time_sync.grpc.pb.h"
#include "common/logging/log.h"
#include "common/runtime/grpc_status.h"
#include "common/spot_client/pose_proto.h"
#include "common/spot_client/robot.h"
#include "google/protobuf/util/time_util.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/channel_arguments.h"

namespace losae::spot {

namespace api = bosdyn::api;
namespace gn = bosdyn::api::graph_nav;
using geometry::Se3;
using google::protobuf::util::TimeUtil;

absl::Status RobotConfig::Validate() const {
  if (address.empty()) return absl::InvalidArgumentError("robot address must be set (HOST:PORT)");
  if (username.empty()) {
    return absl::InvalidArgumentError(
        "robot username must be set (LOSAE_ROBOT_USERNAME or --robot_username)");
  }
  if (tls && root_ca_path.empty()) {
    return absl::InvalidArgumentError("TLS needs the robot's root CA (--robot_ca)");
  }
  if (rpc_timeout <= absl::ZeroDuration() || poll_period <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("timeouts must be positive");
  }
  return absl::OkStatus();
}

absl::Status LoadRobotCredentials(const std::string& password_file, RobotConfig* config) {
  if (const char* user = std::getenv("LOSAE_ROBOT_USERNAME");
      user != nullptr && config->username.empty()) {
    config->username = user;
  }
  if (!password_file.empty()) {
    std::ifstream in(password_file);
    std::string line;
    if (!in || !std::getline(in, line)) {
      return absl::NotFoundError(
          absl::StrCat("cannot read the robot password file ", password_file));
    }
    config->password = std::string(absl::StripAsciiWhitespace(line));
  } else if (const char* password = std::getenv("LOSAE_ROBOT_PASSWORD");
             password != nullptr && config->password.empty()) {
    config->password = password;
  }
  return absl::OkStatus();
}

namespace {

constexpr char kColorSource[] = "hand_color_image";
constexpr char kDepthSource[] = "hand_depth_in_hand_color_frame";

// a_T_b from a frame tree snapshot (frames linked to their parents up to the root).
absl::StatusOr<Se3> Transform(const api::FrameTreeSnapshot& tree, const std::string& a,
                              const std::string& b) {
  auto to_root = [&](const std::string& frame) -> absl::StatusOr<Se3> {
    Se3 root_T_frame;
    std::string current = frame;
    for (int depth = 0; depth < 64; ++depth) {
      auto it = tree.child_to_parent_edge_map().find(current);
      if (it == tree.child_to_parent_edge_map().end()) {
        return absl::NotFoundError(absl::StrCat("frame \"", current, "\" is not in the snapshot"));
      }
      if (it->second.parent_frame_name().empty()) return root_T_frame;
      root_T_frame = PoseFromProto(it->second.parent_tform_child()) * root_T_frame;
      current = it->second.parent_frame_name();
    }
    return absl::DataLossError("frame tree has a cycle");
  };
  absl::StatusOr<Se3> root_T_a = to_root(a);
  if (!root_T_a.ok()) return root_T_a.status();
  absl::StatusOr<Se3> root_T_b = to_root(b);
  if (!root_T_b.ok()) return root_T_b.status();
  return root_T_a->Inverse() * *root_T_b;
}

class GrpcRobot final : public Robot {
 public:
  explicit GrpcRobot(RobotConfig config) : config_(std::move(config)) {}
  ~GrpcRobot() override { StopBackground(); }

  absl::Status Connect() override {
    if (absl::Status status = config_.Validate(); !status.ok()) return status;
    if (config_.tls) {
      std::ifstream in(config_.root_ca_path);
      if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", config_.root_ca_path));
      root_ca_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    if (absl::Status status = Authenticate(false); !status.ok()) return status;
    if (absl::Status status = SyncDirectory(); !status.ok()) return status;
    if (absl::Status status = SyncTime(); !status.ok()) return status;
    if (absl::Status status = AcquireLease(); !status.ok()) return status;
    StartBackground();
    return Localize();
  }

  absl::Status PowerOnAndStand() override {
    if (absl::Status status = CheckEstop(); !status.ok()) return status;
    api::PowerCommandRequest power;
    *power.mutable_lease() = Lease();
    power.set_request(api::PowerCommandRequest::REQUEST_ON_MOTORS);
    api::PowerCommandResponse powered;
    if (absl::Status status =
            Call("power", power, &powered, &api::PowerService::Stub::PowerCommand, "PowerCommand");
        !status.ok()) {
      return status;
    }
    if (absl::Status lease = LeaseResult(powered.lease_use_result()); !lease.ok()) return lease;
    if (powered.status() == api::STATUS_ESTOPPED) {
      return absl::FailedPreconditionError("the robot is estopped: cannot power on");
    }
    if (powered.status() != api::STATUS_SUCCESS && powered.status() != api::STATUS_IN_PROGRESS) {
      return absl::InternalError(
          absl::StrCat("power on failed: ", api::PowerCommandStatus_Name(powered.status())));
    }
    absl::Status on = PollUntil(
        [&]() -> absl::StatusOr<bool> {
          absl::StatusOr<RobotStatus> status = Status();
          if (!status.ok()) return status.status();
          return status->motors_on;
        },
        config_.command_timeout, "motor power on");
    if (!on.ok()) return on;
    api::RobotCommand stand;
    stand.mutable_synchronized_command()->mutable_mobility_command()->mutable_stand_request();
    return Command(stand, [](const api::RobotCommandFeedback& f) {
      return f.synchronized_feedback().mobility_command_feedback().stand_feedback().status() ==
             api::StandCommand::Feedback::STATUS_IS_STANDING;
    });
  }

  absl::Status NavigateTo(const std::string& waypoint_id,
                          const std::function<void(const NavigationProgress&)>& progress) override {
    if (absl::Status lost = LeaseProblem(); !lost.ok()) return lost;
    const absl::Time deadline = absl::Now() + config_.navigate_timeout;
    uint32_t command_id = 0;
    absl::Time next_send = absl::InfinitePast();
    while (absl::Now() < deadline) {
      // As BD's own client does: renew the short-lived command every 0.5 s, so the robot stops
      // soon if this client dies.
      if (absl::Now() >= next_send) {
        gn::NavigateToRequest request;
        *request.add_leases() = Lease();
        request.set_destination_waypoint_id(waypoint_id);
        *request.mutable_end_time() = RobotTime(absl::Now() + absl::Seconds(2));
        request.set_clock_identifier(clock_identifier_);
        request.set_command_id(command_id);
        gn::NavigateToResponse response;
        if (absl::Status status = Call("graph-nav-service", request, &response,
                                       &gn::GraphNavService::Stub::NavigateTo, "NavigateTo");
            !status.ok()) {
          return status;
        }
        for (const api::LeaseUseResult& result : response.lease_use_results()) {
          if (absl::Status lease = LeaseResult(result); !lease.ok()) return lease;
        }
        if (response.status() != gn::NavigateToResponse::STATUS_OK) {
          const std::string name = gn::NavigateToResponse::Status_Name(response.status());
          return response.status() == gn::NavigateToResponse::STATUS_UNKNOWN_WAYPOINT
                     ? absl::NotFoundError(absl::StrCat("NavigateTo ", waypoint_id, ": ", name))
                     : absl::FailedPreconditionError(
                           absl::StrCat("NavigateTo ", waypoint_id, ": ", name));
        }
        command_id = response.command_id();
        next_send = absl::Now() + absl::Milliseconds(500);
      }
      gn::NavigationFeedbackRequest request;
      request.set_command_id(command_id);
      gn::NavigationFeedbackResponse feedback;
      if (absl::Status status =
              Call("graph-nav-service", request, &feedback,
                   &gn::GraphNavService::Stub::NavigationFeedback, "NavigationFeedback");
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
      switch (feedback.status()) {
        case gn::NavigationFeedbackResponse::STATUS_REACHED_GOAL:
          return absl::OkStatus();
        case gn::NavigationFeedbackResponse::STATUS_FOLLOWING_ROUTE:
          break;
        default:
          return absl::AbortedError(absl::StrCat(
              "navigation to ", waypoint_id,
              " failed: ", gn::NavigationFeedbackResponse::Status_Name(feedback.status())));
      }
      absl::SleepFor(config_.poll_period);
    }
    return absl::DeadlineExceededError(absl::StrCat("navigation to ", waypoint_id, " timed out"));
  }

  absl::Status WalkTo(const Pose2& goal) override {
    api::RobotCommand command;
    auto* se2 = command.mutable_synchronized_command()
                    ->mutable_mobility_command()
                    ->mutable_se2_trajectory_request();
    se2->set_se2_frame_name("odom");
    *se2->mutable_end_time() = RobotTime(absl::Now() + config_.command_timeout);
    auto* point = se2->mutable_trajectory()->add_points();
    point->mutable_pose()->mutable_position()->set_x(goal.x);
    point->mutable_pose()->mutable_position()->set_y(goal.y);
    point->mutable_pose()->set_angle(goal.yaw);
    return Command(command, [](const api::RobotCommandFeedback& f) {
      return f.synchronized_feedback()
                 .mobility_command_feedback()
                 .se2_trajectory_feedback()
                 .status() == api::SE2TrajectoryCommand::Feedback::STATUS_AT_GOAL;
    });
  }

  absl::StatusOr<RobotStatus> Status() override {
    RobotStatus status;
    api::RobotStateRequest request;
    api::RobotStateResponse state;
    if (absl::Status s = Call("robot-state", request, &state,
                              &api::RobotStateService::Stub::GetRobotState, "GetRobotState");
        !s.ok()) {
      return s;
    }
    status.motors_on = state.robot_state().power_state().motor_power_state() ==
                       api::PowerState::MOTOR_POWER_STATE_ON;
    absl::StatusOr<Se3> odom_T_body =
        Transform(state.robot_state().kinematic_state().transforms_snapshot(), "odom", "body");
    if (odom_T_body.ok())
      status.odom_pose = {odom_T_body->t.x, odom_T_body->t.y, odom_T_body->Yaw()};
    gn::GetLocalizationStateRequest localization_request;
    gn::GetLocalizationStateResponse localization;
    if (absl::Status s =
            Call("graph-nav-service", localization_request, &localization,
                 &gn::GraphNavService::Stub::GetLocalizationState, "GetLocalizationState");
        !s.ok()) {
      return s;
    }
    status.waypoint_id = localization.localization().waypoint_id();
    status.estopped = !CheckEstop().ok();
    status.lease_problem = std::string(LeaseProblem().message());
    return status;
  }

  absl::StatusOr<RobotMap> DownloadMap() override {
    gn::DownloadGraphRequest request;
    gn::DownloadGraphResponse response;
    if (absl::Status s = Call("graph-nav-service", request, &response,
                              &gn::GraphNavService::Stub::DownloadGraph, "DownloadGraph");
        !s.ok()) {
      return s;
    }
    RobotMap map;
    for (const gn::Waypoint& w : response.graph().waypoints()) {
      const Se3 ko_T_waypoint = PoseFromProto(w.waypoint_tform_ko()).Inverse();
      map.waypoints.push_back(
          {w.id(), w.annotations().name(), ko_T_waypoint.t.x, ko_T_waypoint.t.y});
    }
    for (const gn::Edge& e : response.graph().edges()) {
      const auto& offset = e.from_tform_to().position();
      const double length = e.annotations().has_cost()
                                ? e.annotations().cost().value()
                                : std::sqrt(offset.x() * offset.x() + offset.y() * offset.y() +
                                            offset.z() * offset.z());
      map.edges.push_back({e.id().from_waypoint(), e.id().to_waypoint(), length});
    }
    return map;
  }

  absl::Status SetHandPose(const Se3& body_T_hand) override {
    api::RobotCommand command;
    auto* cartesian = command.mutable_synchronized_command()
                          ->mutable_arm_command()
                          ->mutable_arm_cartesian_command();
    cartesian->set_root_frame_name("body");
    auto* point = cartesian->mutable_pose_trajectory_in_task()->add_points();
    PoseToProto(body_T_hand, point->mutable_pose());
    *point->mutable_time_since_reference() = TimeUtil::MillisecondsToDuration(1000);
    return Command(command, [](const api::RobotCommandFeedback& f) {
      return f.synchronized_feedback().arm_command_feedback().arm_cartesian_feedback().status() ==
             api::ArmCartesianCommand::Feedback::STATUS_TRAJECTORY_COMPLETE;
    });
  }

  absl::StatusOr<CameraImage> Capture() override {
    api::GetImageRequest request;
    for (const char* source : {kColorSource, kDepthSource}) {
      api::ImageRequest* wanted = request.add_image_requests();
      wanted->set_image_source_name(source);
      wanted->set_image_format(api::Image::FORMAT_RAW);
      wanted->set_pixel_format(std::strcmp(source, kDepthSource) == 0
                                   ? api::Image::PIXEL_FORMAT_DEPTH_U16
                                   : api::Image::PIXEL_FORMAT_RGB_U8);
    }
    api::GetImageResponse response;
    if (absl::Status s =
            Call("image", request, &response, &api::ImageService::Stub::GetImage, "GetImage");
        !s.ok()) {
      return s;
    }
    if (response.image_responses_size() != 2) return absl::DataLossError("expected two images");
    CameraImage image;
    for (const api::ImageResponse& r : response.image_responses()) {
      if (r.status() != api::ImageResponse::STATUS_OK) {
        return absl::UnavailableError(absl::StrCat("image ", r.source().name(), ": ",
                                                   api::ImageResponse::Status_Name(r.status())));
      }
      const api::Image& data = r.shot().image();
      const size_t pixels = static_cast<size_t>(data.cols()) * static_cast<size_t>(data.rows());
      if (r.source().name() == kDepthSource) {
        if (data.format() != api::Image::FORMAT_RAW || data.data().size() != pixels * 2) {
          return absl::DataLossError("depth image has an unexpected size or format");
        }
        image.depth_mm.resize(pixels);
        std::memcpy(image.depth_mm.data(), data.data().data(), pixels * 2);
      } else {
        if (data.format() != api::Image::FORMAT_RAW || data.data().size() != pixels * 3) {
          return absl::DataLossError("colour image has an unexpected size or format");
        }
        image.width = data.cols();
        image.height = data.rows();
        image.rgb.assign(data.data().begin(), data.data().end());
        const auto& intrinsics = r.source().pinhole().intrinsics();
        image.fx = intrinsics.focal_length().x();
        image.fy = intrinsics.focal_length().y();
        image.cx = intrinsics.principal_point().x();
        image.cy = intrinsics.principal_point().y();
        absl::StatusOr<Se3> odom_T_camera =
            Transform(r.shot().transforms_snapshot(), "odom", r.shot().frame_name_image_sensor());
        if (!odom_T_camera.ok()) return odom_T_camera.status();
        image.odom_T_camera = *odom_T_camera;
        image.time =
            absl::FromUnixNanos(TimeUtil::TimestampToNanoseconds(r.shot().acquisition_time()));
        std::lock_guard<std::mutex> lock(mu_);
        last_color_ = r;
      }
    }
    return image;
  }

  absl::Status GraspAtPixel(double u, double v) override {
    api::ManipulationApiRequest request;
    *request.mutable_lease() = Lease();
    auto* pick = request.mutable_pick_object_in_image();
    pick->mutable_pixel_xy()->set_x(u);
    pick->mutable_pixel_xy()->set_y(v);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!last_color_.has_value()) {
        return absl::FailedPreconditionError("capture an image before grasping");
      }
      *pick->mutable_transforms_snapshot_for_camera() = last_color_->shot().transforms_snapshot();
      pick->set_frame_name_image_sensor(last_color_->shot().frame_name_image_sensor());
      *pick->mutable_camera_model() = last_color_->source().pinhole();
    }
    api::ManipulationApiResponse response;
    if (absl::Status s =
            Call("manipulation", request, &response,
                 &api::ManipulationApiService::Stub::ManipulationApi, "ManipulationApi");
        !s.ok()) {
      return s;
    }
    if (absl::Status lease = LeaseResult(response.lease_use_result()); !lease.ok()) return lease;
    absl::Status failure;
    absl::Status done = PollUntil(
        [&]() -> absl::StatusOr<bool> {
          api::ManipulationApiFeedbackRequest feedback_request;
          feedback_request.set_manipulation_cmd_id(response.manipulation_cmd_id());
          api::ManipulationApiFeedbackResponse feedback;
          if (absl::Status s = Call("manipulation", feedback_request, &feedback,
                                    &api::ManipulationApiService::Stub::ManipulationApiFeedback,
                                    "ManipulationApiFeedback");
              !s.ok()) {
            return s;
          }
          switch (feedback.current_state()) {
            case api::MANIP_STATE_GRASP_SUCCEEDED:
              return true;
            case api::MANIP_STATE_GRASP_FAILED:
            case api::MANIP_STATE_GRASP_PLANNING_NO_SOLUTION:
            case api::MANIP_STATE_GRASP_FAILED_TO_RAYCAST_INTO_MAP:
              failure = absl::AbortedError(absl::StrCat(
                  "grasp failed: ", api::ManipulationFeedbackState_Name(feedback.current_state())));
              return true;
            default:
              return false;
          }
        },
        config_.command_timeout, "grasp");
    return done.ok() ? failure : done;
  }

  absl::Status Stow() override {
    api::RobotCommand command;
    command.mutable_synchronized_command()
        ->mutable_arm_command()
        ->mutable_named_arm_position_command()
        ->set_position(api::NamedArmPositionsCommand::POSITIONS_STOW);
    return Command(command, [](const api::RobotCommandFeedback& f) {
      return f.synchronized_feedback()
                 .arm_command_feedback()
                 .named_arm_position_feedback()
                 .status() == api::NamedArmPositionsCommand::Feedback::STATUS_COMPLETE;
    });
  }

  absl::Status PowerOff() override {
    api::RobotCommand command;
    command.mutable_full_body_command()->mutable_safe_power_off_request();
    return Command(command, [](const api::RobotCommandFeedback& f) {
      return f.full_body_feedback().safe_power_off_feedback().status() ==
             api::SafePowerOffCommand::Feedback::STATUS_POWERED_OFF;
    });
  }

  absl::Status Disconnect() override {
    StopBackground();
    if (!has_lease_) return absl::OkStatus();
    api::ReturnLeaseRequest request;
    *request.mutable_lease() = Lease();
    api::ReturnLeaseResponse response;
    absl::Status status =
        Call("lease", request, &response, &api::LeaseService::Stub::ReturnLease, "ReturnLease");
    has_lease_ = false;
    if (!status.ok()) return status;
    if (response.status() != api::ReturnLeaseResponse::STATUS_OK) {
      return absl::FailedPreconditionError(
          absl::StrCat("ReturnLease: ", api::ReturnLeaseResponse::Status_Name(response.status())));
    }
    return absl::OkStatus();
  }

 private:
  std::shared_ptr<grpc::Channel> Channel(const std::string& authority) {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = channels_.find(authority);
    if (it != channels_.end()) return it->second;
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(100 << 20);
    args.SetMaxSendMessageSize(100 << 20);
    args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 5000);
    std::shared_ptr<grpc::ChannelCredentials> credentials;
    if (config_.tls) {
      grpc::SslCredentialsOptions ssl;
      ssl.pem_root_certs = root_ca_;
      credentials = grpc::SslCredentials(ssl);
      // Sets both the TLS name check and :authority (SPOT_API.md §1.1).
      args.SetSslTargetNameOverride(authority);
    } else {
      credentials = grpc::InsecureChannelCredentials();
      args.SetString(GRPC_ARG_DEFAULT_AUTHORITY, authority);
    }
    auto channel = grpc::CreateCustomChannel(config_.address, credentials, args);
    channels_[authority] = channel;
    return channel;
  }

  std::string AuthorityOf(const std::string& service) {
    if (service == "auth") return "auth.spot.robot";
    if (service == "directory") return "api.spot.robot";
    if (service == "robot-id") return "id.spot.robot";
    std::lock_guard<std::mutex> lock(mu_);
    auto it = authorities_.find(service);
    return it == authorities_.end() ? "api.spot.robot" : it->second;
  }

  template <typename Request>
  void FillHeader(Request& request) {
    api::RequestHeader* header = request.mutable_header();
    header->set_client_name(config_.client_name);
    *header->mutable_request_timestamp() =
        TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(absl::Now()));
  }

  // One RPC on the service's authority: header filled, token attached, deadline set, and the
  // response header checked (CODE_UNSPECIFIED counts as an error, as in BD's client).
  template <typename Request, typename Response, typename Stub, typename Method>
  absl::Status CallWith(const std::string& service, Request request, Response* response,
                        Method method, const char* name, bool with_token) {
    FillHeader(request);
    Stub stub(Channel(AuthorityOf(service)));
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + config_.rpc_timeout));
    if (with_token) {
      std::lock_guard<std::mutex> lock(mu_);
      context.AddMetadata("authorization", absl::StrCat("Bearer ", token_));
    }
    grpc::Status status = (stub.*method)(&context, request, response);
    if (!status.ok()) return runtime::FromGrpcStatus(status, absl::StrCat(service, ".", name));
    const api::CommonError& error = response->header().error();
    if (error.code() != api::CommonError::CODE_OK) {
      return absl::InternalError(absl::StrCat(service, ".", name, ": robot error ",
                                              api::CommonError::Code_Name(error.code()), " ",
                                              error.message()));
    }
    return absl::OkStatus();
  }

  template <typename Request, typename Response, typename StubT>
  absl::Status Call(const std::string& service, const Request& request, Response* response,
                    grpc::Status (StubT::*method)(grpc::ClientContext*, const Request&, Response*),
                    const char* name) {
    return CallWith<Request, Response, StubT>(service, request, response, method, name, true);
  }

  absl::Status Authenticate(bool refresh) {
    api::GetAuthTokenRequest request;
    if (refresh) {
      std::lock_guard<std::mutex> lock(mu_);
      request.set_token(token_);
    } else {
      request.set_username(config_.username);
      request.set_password(config_.password);
    }
    api::GetAuthTokenResponse response;
    absl::Status status =
        CallWith<api::GetAuthTokenRequest, api::GetAuthTokenResponse, api::AuthService::Stub>(
            "auth", request, &response, &api::AuthService::Stub::GetAuthToken, "GetAuthToken",
            false);
    if (!status.ok()) return status;
    if (response.status() != api::GetAuthTokenResponse::STATUS_OK) {
      // The credentials themselves never appear in the message.
      return absl::UnauthenticatedError(
          absl::StrCat("robot authentication failed: ",
                       api::GetAuthTokenResponse::Status_Name(response.status()),
                       refresh ? "" : absl::StrCat(" (user \"", config_.username, "\")")));
    }
    std::lock_guard<std::mutex> lock(mu_);
    token_ = response.token();
    return absl::OkStatus();
  }

  absl::Status SyncDirectory() {
    api::ListServiceEntriesRequest request;
    api::ListServiceEntriesResponse response;
    absl::Status status =
        Call("directory", request, &response, &api::DirectoryService::Stub::ListServiceEntries,
             "ListServiceEntries");
    if (!status.ok()) return status;
    std::lock_guard<std::mutex> lock(mu_);
    for (const api::ServiceEntry& entry : response.service_entries()) {
      std::string authority = entry.authority();
      if (authority.find('.') == std::string::npos) authority += ".spot.robot";
      authorities_[entry.name()] = authority;
    }
    return absl::OkStatus();
  }

  absl::Status SyncTime() {
    api::TimeSyncUpdateRequest request;
    for (int round = 0; round < 20; ++round) {
      const absl::Time sent = absl::Now();
      api::TimeSyncUpdateResponse response;
      absl::Status status = Call("time-sync", request, &response,
                                 &api::TimeSyncService::Stub::TimeSyncUpdate, "TimeSyncUpdate");
      if (!status.ok()) return status;
      const absl::Time received = absl::Now();
      if (response.state().status() == api::TimeSyncState::STATUS_OK) {
        std::lock_guard<std::mutex> lock(mu_);
        clock_identifier_ = response.clock_identifier();
        clock_skew_ = absl::Nanoseconds(
            TimeUtil::DurationToNanoseconds(response.state().best_estimate().clock_skew()));
        return absl::OkStatus();
      }
      request.set_clock_identifier(response.clock_identifier());
      auto* rt = request.mutable_previous_round_trip();
      *rt->mutable_client_tx() = TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(sent));
      *rt->mutable_server_rx() = response.header().request_received_timestamp();
      *rt->mutable_server_tx() = response.header().response_timestamp();
      *rt->mutable_client_rx() = TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(received));
    }
    return absl::UnavailableError("time sync did not converge");
  }

  google::protobuf::Timestamp RobotTime(absl::Time local) {
    std::lock_guard<std::mutex> lock(mu_);
    return TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(local + clock_skew_));
  }

  absl::Status AcquireLease() {
    api::AcquireLeaseRequest request;
    request.set_resource("body");
    api::AcquireLeaseResponse response;
    absl::Status status =
        Call("lease", request, &response, &api::LeaseService::Stub::AcquireLease, "AcquireLease");
    if (!status.ok()) return status;
    if (response.status() != api::AcquireLeaseResponse::STATUS_OK) {
      return absl::FailedPreconditionError(absl::StrCat(
          "cannot acquire the body lease: ",
          api::AcquireLeaseResponse::Status_Name(response.status()),
          response.lease_owner().client_name().empty()
              ? ""
              : absl::StrCat(" (held by ", response.lease_owner().client_name(), ")")));
    }
    std::lock_guard<std::mutex> lock(mu_);
    lease_ = response.lease();
    has_lease_ = true;
    lease_problem_.clear();
    return absl::OkStatus();
  }

  api::Lease Lease() {
    std::lock_guard<std::mutex> lock(mu_);
    return lease_;
  }

  absl::Status LeaseProblem() {
    std::lock_guard<std::mutex> lock(mu_);
    if (lease_problem_.empty()) return absl::OkStatus();
    return absl::AbortedError(absl::StrCat("lease lost: ", lease_problem_));
  }

  absl::Status LeaseResult(const api::LeaseUseResult& result) {
    if (result.status() == api::LeaseUseResult::STATUS_OK) return absl::OkStatus();
    const std::string problem = api::LeaseUseResult::Status_Name(result.status());
    {
      std::lock_guard<std::mutex> lock(mu_);
      lease_problem_ = problem;
    }
    return absl::AbortedError(absl::StrCat("lease rejected by the robot: ", problem));
  }

  absl::Status CheckEstop() {
    api::GetEstopSystemStatusRequest request;
    api::GetEstopSystemStatusResponse response;
    absl::Status status =
        Call("estop", request, &response, &api::EstopService::Stub::GetEstopSystemStatus,
             "GetEstopSystemStatus");
    if (!status.ok()) return status;
    if (response.status().stop_level() != api::ESTOP_LEVEL_NONE) {
      return absl::FailedPreconditionError(
          absl::StrCat("the robot is estopped (",
                       api::EstopStopLevel_Name(response.status().stop_level()), ")"));
    }
    return absl::OkStatus();
  }

  absl::Status Localize() {
    gn::GetLocalizationStateRequest state_request;
    gn::GetLocalizationStateResponse state;
    absl::Status status =
        Call("graph-nav-service", state_request, &state,
             &gn::GraphNavService::Stub::GetLocalizationState, "GetLocalizationState");
    if (!status.ok()) return status;
    if (!state.localization().waypoint_id().empty()) return absl::OkStatus();
    gn::SetLocalizationRequest request;
    request.set_fiducial_init(gn::SetLocalizationRequest::FIDUCIAL_INIT_NEAREST);
    gn::SetLocalizationResponse response;
    status = Call("graph-nav-service", request, &response,
                  &gn::GraphNavService::Stub::SetLocalization, "SetLocalization");
    if (!status.ok()) return status;
    if (response.status() != gn::SetLocalizationResponse::STATUS_OK) {
      return absl::FailedPreconditionError(absl::StrCat(
          "cannot localize: ", gn::SetLocalizationResponse::Status_Name(response.status())));
    }
    return absl::OkStatus();
  }

  // Sends a RobotCommand and polls its feedback until `done` or the command timeout.
  absl::Status Command(const api::RobotCommand& command,
                       const std::function<bool(const api::RobotCommandFeedback&)>& done) {
    if (absl::Status lost = LeaseProblem(); !lost.ok()) return lost;
    api::RobotCommandRequest request;
    *request.mutable_lease() = Lease();
    *request.mutable_command() = command;
    request.set_clock_identifier(clock_identifier_);
    api::RobotCommandResponse response;
    absl::Status status = Call("robot-command", request, &response,
                               &api::RobotCommandService::Stub::RobotCommand, "RobotCommand");
    if (!status.ok()) return status;
    if (absl::Status lease = LeaseResult(response.lease_use_result()); !lease.ok()) return lease;
    if (response.status() != api::RobotCommandResponse::STATUS_OK) {
      return absl::FailedPreconditionError(absl::StrCat(
          "RobotCommand rejected: ", api::RobotCommandResponse::Status_Name(response.status()),
          response.message().empty() ? "" : absl::StrCat(" (", response.message(), ")")));
    }
    return PollUntil(
        [&]() -> absl::StatusOr<bool> {
          api::RobotCommandFeedbackRequest feedback_request;
          feedback_request.set_robot_command_id(response.robot_command_id());
          api::RobotCommandFeedbackResponse feedback;
          absl::Status s =
              Call("robot-command", feedback_request, &feedback,
                   &api::RobotCommandService::Stub::RobotCommandFeedback, "RobotCommandFeedback");
          if (!s.ok()) return s;
          return done(feedback.feedback());
        },
        config_.command_timeout, "robot command");
  }

  absl::Status PollUntil(const std::function<absl::StatusOr<bool>()>& check, absl::Duration timeout,
                         const char* what) {
    const absl::Time deadline = absl::Now() + timeout;
    while (absl::Now() < deadline) {
      absl::StatusOr<bool> done = check();
      if (!done.ok()) return done.status();
      if (*done) return absl::OkStatus();
      absl::SleepFor(config_.poll_period);
    }
    return absl::DeadlineExceededError(absl::StrCat(what, " did not finish in time"));
  }

  // Retains the lease every lease_retain_period, re-mints the token, refreshes time sync.
  void StartBackground() {
    stop_ = false;
    background_ = std::thread([this] {
      absl::Time next_token = absl::Now() + config_.token_refresh_period;
      absl::Time next_time_sync = absl::Now() + absl::Seconds(60);
      std::unique_lock<std::mutex> lock(stop_mu_);
      while (!stop_cv_.wait_for(lock, absl::ToChronoMilliseconds(config_.lease_retain_period),
                                [this] { return stop_.load(); })) {
        lock.unlock();
        api::RetainLeaseRequest request;
        *request.mutable_lease() = Lease();
        api::RetainLeaseResponse response;
        absl::Status status =
            Call("lease", request, &response, &api::LeaseService::Stub::RetainLease, "RetainLease");
        if (status.ok()) {
          (void)LeaseResult(response.lease_use_result());
        } else {
          log::Warning("lease keep-alive failed", {{"error", status}});
        }
        if (absl::Now() >= next_token) {
          if (absl::Status s = Authenticate(true); !s.ok()) {
            log::Warning("token refresh failed", {{"error", s}});
          }
          next_token = absl::Now() + config_.token_refresh_period;
        }
        if (absl::Now() >= next_time_sync) {
          (void)SyncTime();
          next_time_sync = absl::Now() + absl::Seconds(60);
        }
        lock.lock();
      }
    });
  }

  void StopBackground() {
    {
      std::lock_guard<std::mutex> lock(stop_mu_);
      stop_ = true;
    }
    stop_cv_.notify_all();
    if (background_.joinable()) background_.join();
  }

  RobotConfig config_;
  std::string root_ca_;
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<grpc::Channel>> channels_;
  std::map<std::string, std::string> authorities_;
  std::string token_;
  std::string clock_identifier_;
  absl::Duration clock_skew_;
  api::Lease lease_;
  bool has_lease_ = false;
  std::string lease_problem_;
  std::optional<api::ImageResponse> last_color_;
  std::thread background_;
  std::mutex stop_mu_;
  std::condition_variable stop_cv_;
  std::atomic<bool> stop_{false};
};

}  // namespace

std::unique_ptr<Robot> MakeGrpcRobot(RobotConfig config) {
  return std::make_unique<GrpcRobot>(std::move(config));
}

}  // namespace losae::spot
