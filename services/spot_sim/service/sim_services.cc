#include "services/spot_sim/service/sim_services.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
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
#include "bosdyn/api/robot_id.grpc.pb.h"
#include "bosdyn/api/robot_state.grpc.pb.h"
#include "bosdyn/api/time_sync.grpc.pb.h"
#include "common/geometry/se3.h"
#include "common/runtime/grpc_status.h"
#include "common/spot_client/pose_proto.h"
#include "google/protobuf/util/time_util.h"
#include "grpcpp/server_context.h"
#include "losae/v1/sim_control.grpc.pb.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::sim {

namespace api = bosdyn::api;
namespace gn = bosdyn::api::graph_nav;
using geometry::Se3;
using google::protobuf::Timestamp;
using google::protobuf::util::TimeUtil;

const std::vector<DirectoryEntry>& SimDirectory() {
  static const auto* entries = new std::vector<DirectoryEntry>{
      {"auth", "bosdyn.api.AuthService", "auth.spot.robot"},
      {"directory", "bosdyn.api.DirectoryService", "api.spot.robot"},
      {"robot-id", "bosdyn.api.RobotIdService", "id.spot.robot"},
      {"time-sync", "bosdyn.api.TimeSyncService", "time-sync.spot.robot"},
      {"lease", "bosdyn.api.LeaseService", "api.spot.robot"},
      {"estop", "bosdyn.api.EstopService", "estop.spot.robot"},
      {"power", "bosdyn.api.PowerService", "power.spot.robot"},
      {"robot-state", "bosdyn.api.RobotStateService", "robot-state.spot.robot"},
      {"image", "bosdyn.api.ImageService", "api.spot.robot"},
      {"robot-command", "bosdyn.api.RobotCommandService", "command.spot.robot"},
      {"manipulation", "bosdyn.api.ManipulationApiService", "manipulation.spot.robot"},
      {"graph-nav-service", "bosdyn.api.graph_nav.GraphNavService", "graph-nav.spot.robot"},
  };
  return *entries;
}

namespace {

constexpr char kColorSource[] = "hand_color_image";
constexpr char kDepthSource[] = "hand_depth_in_hand_color_frame";
constexpr char kSensorFrame[] = "hand_color_image_sensor";

// State the services share besides the robot.
struct Shared {
  Shared(SimRobot* r, bool authority) : robot(r), check_authority(authority) {}
  SimRobot* robot;
  const bool check_authority;
  std::mutex mu;
  std::map<std::string, int> time_sync_samples;
  std::atomic<int> clocks{0};
  std::atomic<uint32_t> power_commands{0};
  std::map<uint32_t, api::PowerCommandStatus> power_results;
  // robot_command_id → what each part of it was (a synchronized command has up to three, each
  // with its own feedback) and, for walks, the motion id.
  struct Command {
    enum class FullBody { kNone, kPowerOff, kStop } full_body = FullBody::kNone;
    enum class Mobility { kNone, kStand, kWalk, kStop } mobility = Mobility::kNone;
    enum class Arm { kNone, kCartesian, kNamed, kStalledHolding } arm = Arm::kNone;
    enum class Gripper { kNone, kAtGoal, kApplyingForce } gripper = Gripper::kNone;
    uint32_t motion = 0;
  };
  std::map<uint32_t, Command> commands;
  std::atomic<uint32_t> next_command{1};
};

// The robot's clock: the host's, off by the configured skew (SimConfig::clock_skew), which a
// client estimates by time sync and must add to its own clock for every end time it sends.
Timestamp RobotNow(const Shared* s) {
  return TimeUtil::NanosecondsToTimestamp(
      absl::ToUnixNanos(absl::Now() + s->robot->clock_skew()));
}

absl::Time LocalFromRobot(const Shared* s, const Timestamp& robot_time) {
  return absl::FromUnixNanos(TimeUtil::TimestampToNanoseconds(robot_time)) -
         s->robot->clock_skew();
}

// A command's end time is on the robot's clock: a client that never synced its clock (or names a
// clock the robot does not know) is refused, and an end time not set or already past has expired
// (BD's services require one: it is what stops a runaway command).
struct CommandTime {
  enum Verdict { kOk, kNoTimeSync, kExpired } verdict = kOk;
  absl::Time end_local;  // the end time on the host's clock, when kOk
};
CommandTime CheckCommandTime(Shared* s, const std::string& clock, const Timestamp& end_time) {
  {
    std::lock_guard<std::mutex> lock(s->mu);
    auto it = s->time_sync_samples.find(clock);
    if (clock.empty() || it == s->time_sync_samples.end() || it->second < 3)
      return {CommandTime::kNoTimeSync, {}};
  }
  const bool set = end_time.seconds() != 0 || end_time.nanos() != 0;
  if (!set || end_time <= RobotNow(s)) return {CommandTime::kExpired, {}};
  return {CommandTime::kOk, LocalFromRobot(s, end_time)};
}

// Sets the response's STATUS_NO_TIMESYNC or STATUS_EXPIRED (both command responses have them);
// false when the command may run.
template <typename Response>
bool RefusedForTime(const CommandTime& time, Response* response) {
  if (time.verdict == CommandTime::kNoTimeSync) response->set_status(Response::STATUS_NO_TIMESYNC);
  if (time.verdict == CommandTime::kExpired) response->set_status(Response::STATUS_EXPIRED);
  return time.verdict != CommandTime::kOk;
}

template <typename Request, typename Response>
void Header(const Shared* s, const Request& request, Response* response,
            const Timestamp& received) {
  api::ResponseHeader* header = response->mutable_header();
  *header->mutable_request_header() = request.header();
  *header->mutable_request_received_timestamp() = received;
  *header->mutable_response_timestamp() = RobotNow(s);
  // An error the method put in the header stays.
  if (header->error().code() == api::CommonError::CODE_UNSPECIFIED)
    header->mutable_error()->set_code(api::CommonError::CODE_OK);
}

void Latency(SimRobot* robot) {
  const int ms = robot->faults().added_latency_ms;
  if (ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

// Every call passes here first, as through the robot's API proxy: it routes by :authority, so a
// call must name its service's (SPOT_API.md §1.1); and every service but auth and robot-id wants
// "authorization: Bearer <token>".
grpc::Status Admit(const grpc::ServerContext* context, Shared* s, absl::string_view service,
                   bool needs_token = true) {
  if (s->check_authority) {
    const grpc::string_ref got = context->ExperimentalGetAuthority();
    for (const DirectoryEntry& entry : SimDirectory()) {
      if (entry.name != service) continue;
      if (absl::string_view(got.data(), got.size()) != entry.authority) {
        return grpc::Status(grpc::StatusCode::UNIMPLEMENTED,
                            absl::StrCat("no ", service, " service at :authority \"",
                                         absl::string_view(got.data(), got.size()),
                                         "\": it is served at ", entry.authority));
      }
    }
  }
  if (!needs_token) return grpc::Status::OK;
  SimRobot* robot = s->robot;
  const auto& metadata = context->client_metadata();
  auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "missing authorization metadata (call AuthService.GetAuthToken first)");
  }
  const std::string value(it->second.data(), it->second.size());
  if (!absl::StartsWith(value, "Bearer ") || !robot->access().TokenValid(value.substr(7))) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "invalid or expired token");
  }
  return grpc::Status::OK;
}

// Spot API statuses: the simulator's typed failures as the Spot API's enums, in one place.
gn::NavigateToResponse::Status NavigateRefusal(const absl::Status& refused) {
  if (refused.code() == absl::StatusCode::kNotFound)
    return gn::NavigateToResponse::STATUS_UNKNOWN_WAYPOINT;
  if (MotionFailureOf(refused) == MotionFailure::kNoPath)
    return gn::NavigateToResponse::STATUS_NO_PATH;
  return gn::NavigateToResponse::STATUS_ROBOT_IMPAIRED;
}

gn::NavigationFeedbackResponse::Status NavigationFailure(MotionFailure failure) {
  switch (failure) {
    case MotionFailure::kStuck:
      return gn::NavigationFeedbackResponse::STATUS_STUCK;
    case MotionFailure::kUnknownCommand:
      return gn::NavigationFeedbackResponse::STATUS_UNKNOWN;
    case MotionFailure::kTimedOut:
      return gn::NavigationFeedbackResponse::STATUS_COMMAND_TIMED_OUT;
    case MotionFailure::kOverridden:
      return gn::NavigationFeedbackResponse::STATUS_COMMAND_OVERRIDDEN;
    default:
      // Estopped, powered off: the robot cannot go on.
      return gn::NavigationFeedbackResponse::STATUS_ROBOT_IMPAIRED;
  }
}

// What the robot's API proxy does for one service (SPOT_API.md §1.1): the :authority it routes
// by, whether it wants a user token, and whether the injected latency applies.
struct Admission {
  absl::string_view service;
  bool needs_token = true;
  bool latency = false;
};

// The preamble and the ending every Spot service method shares: on entry, the time the request
// arrived, the proxy's admission and the injected latency; however an admitted method returns,
// the response header (the request's echoed, both timestamps, CODE_OK unless the method set an
// error).
template <typename Request, typename Response>
class SpotCall {
 public:
  SpotCall(const grpc::ServerContext* context, Shared* s, const Admission& admission,
           const Request& request, Response* response)
      : s_(s), request_(request), response_(response), received_(RobotNow(s)) {
    admitted_ = Admit(context, s, admission.service, admission.needs_token);
    if (admitted_.ok() && admission.latency) Latency(s->robot);
  }
  SpotCall(const SpotCall&) = delete;
  SpotCall& operator=(const SpotCall&) = delete;
  ~SpotCall() {
    if (admitted_.ok()) Header(s_, request_, response_, received_);
  }
  // OK, or the refusal to return.
  const grpc::Status& admitted() const { return admitted_; }
  const Timestamp& received() const { return received_; }

 private:
  const Shared* s_;
  const Request& request_;
  Response* response_;
  const Timestamp received_;
  grpc::Status admitted_;
};

SimLease FromProto(const api::Lease& lease) {
  SimLease out;
  out.resource = lease.resource();
  out.epoch = lease.epoch();
  out.sequence.assign(lease.sequence().begin(), lease.sequence().end());
  return out;
}

void ToProto(const SimLease& lease, api::Lease* out) {
  out->set_resource(lease.resource);
  out->set_epoch(lease.epoch);
  for (uint32_t s : lease.sequence) out->add_sequence(s);
  out->add_client_names(lease.owner);
}

api::LeaseUseResult::Status LeaseStatus(LeaseCheck check) {
  switch (check) {
    case LeaseCheck::kOk:
      return api::LeaseUseResult::STATUS_OK;
    case LeaseCheck::kInvalid:
      return api::LeaseUseResult::STATUS_INVALID_LEASE;
    case LeaseCheck::kOlder:
      return api::LeaseUseResult::STATUS_OLDER;
    case LeaseCheck::kRevoked:
      return api::LeaseUseResult::STATUS_REVOKED;
    case LeaseCheck::kWrongEpoch:
      return api::LeaseUseResult::STATUS_WRONG_EPOCH;
    case LeaseCheck::kUnmanaged:
      return api::LeaseUseResult::STATUS_UNMANAGED;
  }
  return api::LeaseUseResult::STATUS_UNKNOWN;
}

// Checks the lease of a command and fills its LeaseUseResult; true when the command may run.
bool UseLease(SimRobot* robot, const api::Lease& lease, api::LeaseUseResult* result) {
  const LeaseCheck check = robot->access().CheckLease(FromProto(lease));
  result->set_status(LeaseStatus(check));
  *result->mutable_attempted_lease() = lease;
  if (std::optional<SimLease> current = robot->access().current_lease()) {
    ToProto(*current, result->mutable_latest_known_lease());
  }
  return check == LeaseCheck::kOk;
}

Se3 CameraToSe3(const CameraPose& pose) {
  return Se3::FromMatrix({pose.position.x, pose.position.y, pose.position.z}, pose.rotation);
}

void AddEdge(api::FrameTreeSnapshot* tree, const std::string& child, const std::string& parent,
             const Se3& parent_tform_child) {
  api::FrameTreeSnapshot::ParentEdge& edge = (*tree->mutable_child_to_parent_edge_map())[child];
  edge.set_parent_frame_name(parent);
  spot::PoseToProto(parent_tform_child, edge.mutable_parent_tform_child());
}

Se3 ToSe3(const BodyPose& pose) { return Se3::FromYaw(pose.x, pose.y, 0, pose.yaw); }

// The hand (BD's "hand" frame: x along the gripper, where the camera looks) in the body frame.
Se3 BodyTHand(const GroundTruth& truth) {
  const double cy = std::cos(truth.hand_yaw), sy = std::sin(truth.hand_yaw);
  const double cp = std::cos(truth.hand_pitch), sp = std::sin(truth.hand_pitch);
  const geometry::Vec3 x = {cp * cy, cp * sy, -sp}, y = {-sy, cy, 0};
  const geometry::Vec3 z = {x.y * y.z - x.z * y.y, x.z * y.x - x.x * y.z, x.x * y.y - x.y * y.x};
  return Se3::FromMatrix({truth.hand_in_body.x, truth.hand_in_body.y, truth.hand_in_body.z},
                         {x.x, y.x, z.x, x.y, y.y, z.y, x.z, y.z, z.z});
}

// body is the root, as on the robot; "odom" and "vision" drift from the map, each its own way, and
// start wherever the robot booted; "flat_body" is the body without roll and pitch (the simulated
// body has none); "hand" is the gripper; the camera's sensor frame hangs off the body.
void FrameTree(SimRobot* robot, const CameraPose* camera, api::FrameTreeSnapshot* tree) {
  AddEdge(tree, "body", "", Se3{});
  AddEdge(tree, "flat_body", "body", Se3{});
  AddEdge(tree, "odom", "body", ToSe3(robot->odom_body()).Inverse());
  AddEdge(tree, "vision", "body", ToSe3(robot->vision_body()).Inverse());
  AddEdge(tree, "hand", "body", BodyTHand(robot->Truth()));
  const Se3 map_T_camera = CameraToSe3(camera != nullptr ? *camera : robot->camera_pose());
  AddEdge(tree, kSensorFrame, "body", ToSe3(robot->body()).Inverse() * map_T_camera);
}

class AuthServiceImpl final : public api::AuthService::Service {
 public:
  explicit AuthServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status GetAuthToken(grpc::ServerContext* context, const api::GetAuthTokenRequest* request,
                            api::GetAuthTokenResponse* response) override {
    SpotCall call(context, s_, {"auth", false, true}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    absl::StatusOr<std::string> token =
        request->token().empty()
            ? s_->robot->access().Login(request->username(), request->password())
            : s_->robot->access().Refresh(request->token());
    if (token.ok()) {
      response->set_status(api::GetAuthTokenResponse::STATUS_OK);
      response->set_token(*token);
    } else {
      response->set_status(request->token().empty()
                               ? api::GetAuthTokenResponse::STATUS_INVALID_LOGIN
                               : api::GetAuthTokenResponse::STATUS_INVALID_TOKEN);
    }
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

class RobotIdServiceImpl final : public api::RobotIdService::Service {
 public:
  explicit RobotIdServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status GetRobotId(grpc::ServerContext* context, const api::RobotIdRequest* request,
                          api::RobotIdResponse* response) override {
    SpotCall call(context, s_, {"robot-id", false, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    api::RobotId* id = response->mutable_robot_id();
    id->set_serial_number(s_->robot->serial_number());
    id->set_species("spot");
    id->set_version("losae-spot-sim");
    id->set_nickname(s_->robot->world().name);
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

class DirectoryServiceImpl final : public api::DirectoryService::Service {
 public:
  explicit DirectoryServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status ListServiceEntries(grpc::ServerContext* context,
                                  const api::ListServiceEntriesRequest* request,
                                  api::ListServiceEntriesResponse* response) override {
    SpotCall call(context, s_, {"directory", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    for (const DirectoryEntry& entry : SimDirectory()) {
      api::ServiceEntry* out = response->add_service_entries();
      out->set_name(entry.name);
      out->set_type(entry.type);
      out->set_authority(entry.authority);
      out->set_user_token_required(std::string(entry.name) != "auth" &&
                                   std::string(entry.name) != "robot-id");
      *out->mutable_last_update() = call.received();
    }
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

class TimeSyncServiceImpl final : public api::TimeSyncService::Service {
 public:
  explicit TimeSyncServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status TimeSyncUpdate(grpc::ServerContext* context,
                              const api::TimeSyncUpdateRequest* request,
                              api::TimeSyncUpdateResponse* response) override {
    SpotCall call(context, s_, {"time-sync", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    std::string clock = request->clock_identifier();
    if (clock.empty()) clock = absl::StrCat("sim-clock-", ++s_->clocks);
    int samples = 0;
    {
      std::lock_guard<std::mutex> lock(s_->mu);
      samples = request->has_previous_round_trip() ? ++s_->time_sync_samples[clock]
                                                   : s_->time_sync_samples[clock];
    }
    response->set_clock_identifier(clock);
    api::TimeSyncState* state = response->mutable_state();
    if (request->has_previous_round_trip()) {
      const auto& rt = request->previous_round_trip();
      const auto rtt = (rt.client_rx() - rt.client_tx()) - (rt.server_tx() - rt.server_rx());
      *response->mutable_previous_estimate()->mutable_round_trip_time() = rtt;
      // As the robot's NTP-style estimate: the mean of the two one-way offsets (server timestamps
      // are on the robot's clock, the client's on its own).
      const int64_t skew_ns =
          (TimeUtil::DurationToNanoseconds(rt.server_rx() - rt.client_tx()) +
           TimeUtil::DurationToNanoseconds(rt.server_tx() - rt.client_rx())) /
          2;
      *response->mutable_previous_estimate()->mutable_clock_skew() =
          TimeUtil::NanosecondsToDuration(skew_ns);
    }
    // Like the robot, a few round trips are needed before the estimate is trusted.
    if (samples >= 3) {
      state->set_status(api::TimeSyncState::STATUS_OK);
      *state->mutable_best_estimate() = response->previous_estimate();
      *state->mutable_measurement_time() = call.received();
    } else {
      state->set_status(api::TimeSyncState::STATUS_MORE_SAMPLES_NEEDED);
    }
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

class LeaseServiceImpl final : public api::LeaseService::Service {
 public:
  explicit LeaseServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status AcquireLease(grpc::ServerContext* context, const api::AcquireLeaseRequest* request,
                            api::AcquireLeaseResponse* response) override {
    return Acquire(context, *request, response, false);
  }
  grpc::Status TakeLease(grpc::ServerContext* context, const api::TakeLeaseRequest* request,
                         api::TakeLeaseResponse* response) override {
    return Acquire(context, *request, response, true);
  }
  grpc::Status ReturnLease(grpc::ServerContext* context, const api::ReturnLeaseRequest* request,
                           api::ReturnLeaseResponse* response) override {
    SpotCall call(context, s_, {"lease", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    const LeaseCheck check = s_->robot->access().ReturnLease(FromProto(request->lease()));
    response->set_status(check == LeaseCheck::kOk ? api::ReturnLeaseResponse::STATUS_OK
                         : check == LeaseCheck::kInvalid
                             ? api::ReturnLeaseResponse::STATUS_INVALID_RESOURCE
                             : api::ReturnLeaseResponse::STATUS_NOT_ACTIVE_LEASE);
    return grpc::Status::OK;
  }
  grpc::Status ListLeases(grpc::ServerContext* context, const api::ListLeasesRequest* request,
                          api::ListLeasesResponse* response) override {
    SpotCall call(context, s_, {"lease", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    for (const SimAccess::ResourceLease& entry : s_->robot->access().ListLeases()) {
      api::LeaseResource* out = response->add_resources();
      out->set_resource(entry.resource);
      if (!entry.lease.has_value()) continue;
      ToProto(*entry.lease, out->mutable_lease());
      out->mutable_lease_owner()->set_client_name(entry.lease->owner);
      out->set_is_stale(entry.stale);
    }
    // body ⊃ {mobility, full-arm ⊃ {arm, gripper}}, built from the simulator's one tree.
    std::map<std::string, api::ResourceTree*> nodes;
    for (const LeaseResourceNode& node : LeaseResourceTree()) {
      api::ResourceTree* tree = node.parent.empty()
                                    ? response->mutable_resource_tree()
                                    : nodes.at(node.parent)->add_sub_resources();
      tree->set_resource(node.resource);
      nodes[node.resource] = tree;
    }
    return grpc::Status::OK;
  }
  grpc::Status RetainLease(grpc::ServerContext* context, const api::RetainLeaseRequest* request,
                           api::RetainLeaseResponse* response) override {
    SpotCall call(context, s_, {"lease", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    UseLease(s_->robot, request->lease(), response->mutable_lease_use_result());
    return grpc::Status::OK;
  }

 private:
  template <typename Request, typename Response>
  grpc::Status Acquire(grpc::ServerContext* context, const Request& request, Response* response,
                       bool take) {
    SpotCall call(context, s_, {"lease", true, false}, request, response);
    if (!call.admitted().ok()) return call.admitted();
    const std::string client =
        request.header().client_name().empty() ? context->peer() : request.header().client_name();
    absl::StatusOr<SimLease> lease =
        s_->robot->access().AcquireLease(request.resource(), client, take);
    if (lease.ok()) {
      response->set_status(Response::STATUS_OK);
      ToProto(*lease, response->mutable_lease());
      response->mutable_lease_owner()->set_client_name(client);
    } else if (lease.status().code() == absl::StatusCode::kInvalidArgument) {
      response->set_status(Response::STATUS_INVALID_RESOURCE);
    } else {
      if constexpr (std::is_same_v<Response, api::AcquireLeaseResponse>) {
        response->set_status(api::AcquireLeaseResponse::STATUS_RESOURCE_ALREADY_CLAIMED);
      }
      if (std::optional<SimLease> current = s_->robot->access().current_lease()) {
        response->mutable_lease_owner()->set_client_name(current->owner);
      }
    }
    return grpc::Status::OK;
  }
  Shared* s_;
};

absl::Duration FromProto(const google::protobuf::Duration& d) {
  return absl::Nanoseconds(TimeUtil::DurationToNanoseconds(d));
}

google::protobuf::Duration ToProto(absl::Duration d) {
  return TimeUtil::NanosecondsToDuration(absl::ToInt64Nanoseconds(d));
}

EstopEndpointSpec FromProto(const api::EstopEndpoint& e) {
  return {e.role(), e.name(), e.unique_id(), FromProto(e.timeout()),
          FromProto(e.cut_power_timeout())};
}

void ToProto(const EstopEndpointSpec& e, api::EstopEndpoint* out) {
  out->set_role(e.role);
  out->set_name(e.name);
  out->set_unique_id(e.unique_id);
  *out->mutable_timeout() = ToProto(e.timeout);
  if (e.cut_power_timeout > absl::ZeroDuration())
    *out->mutable_cut_power_timeout() = ToProto(e.cut_power_timeout);
}

void ToProto(const EstopConfigSpec& config, api::EstopConfig* out) {
  out->set_unique_id(config.unique_id);
  for (const EstopEndpointSpec& e : config.endpoints) ToProto(e, out->add_endpoints());
}

api::EstopStopLevel ToProto(EstopLevel level) {
  switch (level) {
    case EstopLevel::kNone:
      return api::ESTOP_LEVEL_NONE;
    case EstopLevel::kSettleThenCut:
      return api::ESTOP_LEVEL_SETTLE_THEN_CUT;
    case EstopLevel::kCut:
      return api::ESTOP_LEVEL_CUT;
  }
  return api::ESTOP_LEVEL_UNKNOWN;
}

// The software estop as BD's EstopService serves it (SPOT_API.md §8); the simulator's operator
// estop (SimControl.SetFaults) shows as CUT on top.
class EstopServiceImpl final : public api::EstopService::Service {
 public:
  explicit EstopServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status GetEstopSystemStatus(grpc::ServerContext* context,
                                    const api::GetEstopSystemStatusRequest* request,
                                    api::GetEstopSystemStatusResponse* response) override {
    SpotCall call(context, s_, {"estop", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    const EstopStatus status = s_->robot->EstopState();
    api::EstopSystemStatus* out = response->mutable_status();
    out->set_stop_level(ToProto(status.level));
    out->set_stop_level_details(status.details);
    for (const EstopEndpointStatus& e : status.endpoints) {
      api::EstopEndpointWithStatus* endpoint = out->add_endpoints();
      ToProto(e.endpoint, endpoint->mutable_endpoint());
      endpoint->set_stop_level(ToProto(e.level));
      if (e.since_valid_check_in.has_value())
        *endpoint->mutable_time_since_valid_response() = ToProto(*e.since_valid_check_in);
    }
    return grpc::Status::OK;
  }
  grpc::Status GetEstopConfig(grpc::ServerContext* context,
                              const api::GetEstopConfigRequest* request,
                              api::GetEstopConfigResponse* response) override {
    SpotCall call(context, s_, {"estop", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    *response->mutable_request() = *request;
    ToProto(s_->robot->estop().config(), response->mutable_active_config());
    return grpc::Status::OK;
  }
  grpc::Status SetEstopConfig(grpc::ServerContext* context,
                              const api::SetEstopConfigRequest* request,
                              api::SetEstopConfigResponse* response) override {
    SpotCall call(context, s_, {"estop", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    *response->mutable_request() = *request;
    std::vector<EstopEndpointSpec> endpoints;
    for (const api::EstopEndpoint& e : request->config().endpoints())
      endpoints.push_back(FromProto(e));
    EstopConfigSpec active;
    switch (s_->robot->SetEstopConfig(request->target_config_id(), std::move(endpoints), &active)) {
      case EstopSetResult::kOk:
        response->set_status(api::SetEstopConfigResponse::STATUS_SUCCESS);
        break;
      case EstopSetResult::kInvalidId:
        response->set_status(api::SetEstopConfigResponse::STATUS_INVALID_ID);
        break;
      case EstopSetResult::kMotorsOn:
        response->set_status(api::SetEstopConfigResponse::STATUS_MOTORS_ON);
        break;
      case EstopSetResult::kInvalidEndpoint:
        response->mutable_header()->mutable_error()->set_code(
            api::CommonError::CODE_INVALID_REQUEST);
        response->mutable_header()->mutable_error()->set_message(
            "every endpoint needs a role and a positive timeout (PDB_rooted: at most 65530 s), "
            "and a cut_power_timeout that is not negative");
        break;
    }
    ToProto(active, response->mutable_active_config());
    return grpc::Status::OK;
  }
  grpc::Status RegisterEstopEndpoint(grpc::ServerContext* context,
                                     const api::RegisterEstopEndpointRequest* request,
                                     api::RegisterEstopEndpointResponse* response) override {
    SpotCall call(context, s_, {"estop", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    *response->mutable_request() = *request;
    EstopEndpointSpec registered;
    switch (s_->robot->estop().Register(request->target_config_id(),
                                        FromProto(request->target_endpoint()),
                                        FromProto(request->new_endpoint()), absl::Now(),
                                        &registered)) {
      case EstopRegisterResult::kOk:
        response->set_status(api::RegisterEstopEndpointResponse::STATUS_SUCCESS);
        ToProto(registered, response->mutable_new_endpoint());
        break;
      case EstopRegisterResult::kEndpointMismatch:
        response->set_status(api::RegisterEstopEndpointResponse::STATUS_ENDPOINT_MISMATCH);
        break;
      case EstopRegisterResult::kConfigMismatch:
        response->set_status(api::RegisterEstopEndpointResponse::STATUS_CONFIG_MISMATCH);
        break;
      case EstopRegisterResult::kInvalidEndpoint:
        response->set_status(api::RegisterEstopEndpointResponse::STATUS_INVALID_ENDPOINT);
        break;
    }
    return grpc::Status::OK;
  }
  grpc::Status DeregisterEstopEndpoint(grpc::ServerContext* context,
                                       const api::DeregisterEstopEndpointRequest* request,
                                       api::DeregisterEstopEndpointResponse* response) override {
    SpotCall call(context, s_, {"estop", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    *response->mutable_request() = *request;
    switch (s_->robot->DeregisterEstop(request->target_config_id(),
                                       FromProto(request->target_endpoint()))) {
      case EstopDeregisterResult::kOk:
        response->set_status(api::DeregisterEstopEndpointResponse::STATUS_SUCCESS);
        break;
      case EstopDeregisterResult::kEndpointMismatch:
        response->set_status(api::DeregisterEstopEndpointResponse::STATUS_ENDPOINT_MISMATCH);
        break;
      case EstopDeregisterResult::kConfigMismatch:
        response->set_status(api::DeregisterEstopEndpointResponse::STATUS_CONFIG_MISMATCH);
        break;
      case EstopDeregisterResult::kMotorsOn:
        response->set_status(api::DeregisterEstopEndpointResponse::STATUS_MOTORS_ON);
        break;
    }
    return grpc::Status::OK;
  }
  grpc::Status EstopCheckIn(grpc::ServerContext* context, const api::EstopCheckInRequest* request,
                            api::EstopCheckInResponse* response) override {
    SpotCall call(context, s_, {"estop", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    *response->mutable_request() = *request;
    EstopLevel level = EstopLevel::kCut;
    switch (request->stop_level()) {
      case api::ESTOP_LEVEL_NONE:
        level = EstopLevel::kNone;
        break;
      case api::ESTOP_LEVEL_SETTLE_THEN_CUT:
        level = EstopLevel::kSettleThenCut;
        break;
      case api::ESTOP_LEVEL_CUT:
        break;
      default:
        response->mutable_header()->mutable_error()->set_code(
            api::CommonError::CODE_INVALID_REQUEST);
        response->mutable_header()->mutable_error()->set_message(
            "stop_level must be ESTOP_LEVEL_CUT, ESTOP_LEVEL_SETTLE_THEN_CUT or ESTOP_LEVEL_NONE");
        return grpc::Status::OK;
    }
    uint64_t next_challenge = 0;
    const EstopCheckInResult result =
        s_->robot->estop().CheckIn(request->endpoint().unique_id(), request->challenge(),
                                   request->response(), level, absl::Now(), &next_challenge);
    switch (result) {
      case EstopCheckInResult::kOk:
        response->set_status(api::EstopCheckInResponse::STATUS_OK);
        break;
      case EstopCheckInResult::kEndpointUnknown:
        response->set_status(api::EstopCheckInResponse::STATUS_ENDPOINT_UNKNOWN);
        break;
      case EstopCheckInResult::kIncorrectChallengeResponse:
        response->set_status(api::EstopCheckInResponse::STATUS_INCORRECT_CHALLENGE_RESPONSE);
        break;
    }
    if (result != EstopCheckInResult::kEndpointUnknown) response->set_challenge(next_challenge);
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

class PowerServiceImpl final : public api::PowerService::Service {
 public:
  explicit PowerServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status PowerCommand(grpc::ServerContext* context, const api::PowerCommandRequest* request,
                            api::PowerCommandResponse* response) override {
    SpotCall call(context, s_, {"power", true, true}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    if (!UseLease(s_->robot, request->lease(), response->mutable_lease_use_result())) {
      return grpc::Status::OK;
    }
    absl::Status status;
    switch (request->request()) {
      case api::PowerCommandRequest::REQUEST_ON_MOTORS:
        status = s_->robot->PowerOn();
        break;
      case api::PowerCommandRequest::REQUEST_OFF_MOTORS:
        status = s_->robot->PowerOff();
        break;
      default:
        response->set_status(api::STATUS_INTERNAL_ERROR);
        return grpc::Status::OK;
    }
    // Power-on refused: the estop (SPOT_API.md §9: STATUS_ESTOPPED, or KEEPALIVE_MOTORS_OFF when
    // an endpoint's check-ins stopped). The command's feedback says the same.
    const api::PowerCommandStatus result = status.ok() ? api::STATUS_SUCCESS : api::STATUS_ESTOPPED;
    response->set_status(result);
    const uint32_t id = ++s_->power_commands;
    response->set_power_command_id(id);
    std::lock_guard<std::mutex> lock(s_->mu);
    s_->power_results[id] = result;
    KeepNewestCommands(s_->power_results);
    return grpc::Status::OK;
  }
  grpc::Status PowerCommandFeedback(grpc::ServerContext* context,
                                    const api::PowerCommandFeedbackRequest* request,
                                    api::PowerCommandFeedbackResponse* response) override {
    SpotCall call(context, s_, {"power", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    std::lock_guard<std::mutex> lock(s_->mu);
    auto it = s_->power_results.find(request->power_command_id());
    response->set_status(it == s_->power_results.end() ? api::STATUS_UNKNOWN : it->second);
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

class RobotStateServiceImpl final : public api::RobotStateService::Service {
 public:
  explicit RobotStateServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status GetRobotState(grpc::ServerContext* context, const api::RobotStateRequest* request,
                             api::RobotStateResponse* response) override {
    SpotCall call(context, s_, {"robot-state", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    const GroundTruth truth = s_->robot->Truth();
    api::RobotState* state = response->mutable_robot_state();
    *state->mutable_power_state()->mutable_timestamp() = call.received();
    state->mutable_power_state()->set_motor_power_state(
        truth.motors_on ? api::PowerState::MOTOR_POWER_STATE_ON
                        : api::PowerState::MOTOR_POWER_STATE_OFF);
    *state->mutable_kinematic_state()->mutable_acquisition_timestamp() = call.received();
    FrameTree(s_->robot, nullptr, state->mutable_kinematic_state()->mutable_transforms_snapshot());
    api::ManipulatorState* arm = state->mutable_manipulator_state();
    const bool holding = !truth.held_object.empty();
    arm->set_is_gripper_holding_item(holding);
    arm->set_stow_state(truth.arm_stowed ? api::ManipulatorState::STOWSTATE_STOWED
                                         : api::ManipulatorState::STOWSTATE_DEPLOYED);
    // Closed on a tool, the claw stays as wide as the tool.
    arm->set_gripper_open_percentage(holding ? 35 : 100 * truth.gripper_open);
    // A tool held in the gripper can be carried in front, not stowed on the back.
    arm->set_carry_state(holding ? api::ManipulatorState::CARRY_STATE_CARRIABLE
                                 : api::ManipulatorState::CARRY_STATE_UNKNOWN);
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

void DescribeSource(const PinholeCamera& camera, bool depth, api::ImageSource* source) {
  source->set_name(depth ? kDepthSource : kColorSource);
  source->set_cols(camera.width);
  source->set_rows(camera.height);
  source->set_depth_scale(depth ? 1000.0 : 0.0);
  auto* intrinsics = source->mutable_pinhole()->mutable_intrinsics();
  intrinsics->mutable_focal_length()->set_x(camera.fx);
  intrinsics->mutable_focal_length()->set_y(camera.fy);
  intrinsics->mutable_principal_point()->set_x(camera.cx);
  intrinsics->mutable_principal_point()->set_y(camera.cy);
  source->set_image_type(depth ? api::ImageSource::IMAGE_TYPE_DEPTH
                               : api::ImageSource::IMAGE_TYPE_VISUAL);
  source->add_pixel_formats(depth ? api::Image::PIXEL_FORMAT_DEPTH_U16
                                  : api::Image::PIXEL_FORMAT_RGB_U8);
  source->add_image_formats(api::Image::FORMAT_RAW);
  if (!depth) source->add_image_formats(api::Image::FORMAT_JPEG);
}

class ImageServiceImpl final : public api::ImageService::Service {
 public:
  explicit ImageServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status ListImageSources(grpc::ServerContext* context,
                                const api::ListImageSourcesRequest* request,
                                api::ListImageSourcesResponse* response) override {
    SpotCall call(context, s_, {"image", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    const PinholeCamera camera;
    DescribeSource(camera, false, response->add_image_sources());
    DescribeSource(camera, true, response->add_image_sources());
    return grpc::Status::OK;
  }

  grpc::Status GetImage(grpc::ServerContext* context, const api::GetImageRequest* request,
                        api::GetImageResponse* response) override {
    SpotCall call(context, s_, {"image", true, true}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    if (request->image_requests_size() == 0 || request->image_requests_size() > 8) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "ask for 1 to 8 image sources");
    }
    // One capture for all sources, so colour and depth stay aligned.
    absl::StatusOr<Capture> capture = s_->robot->CaptureHand();
    for (const api::ImageRequest& wanted : request->image_requests()) {
      api::ImageResponse* out = response->add_image_responses();
      const bool depth = wanted.image_source_name() == kDepthSource;
      if (!depth && wanted.image_source_name() != kColorSource) {
        out->set_status(api::ImageResponse::STATUS_UNKNOWN_CAMERA);
        continue;
      }
      if (!capture.ok()) {
        out->set_status(api::ImageResponse::STATUS_IMAGE_DATA_ERROR);
        continue;
      }
      DescribeSource(capture->camera, depth, out->mutable_source());
      api::ImageCapture* shot = out->mutable_shot();
      shot->set_frame_name_image_sensor(kSensorFrame);
      *shot->mutable_acquisition_time() = call.received();
      FrameTree(s_->robot, &capture->camera_pose, shot->mutable_transforms_snapshot());
      api::Image* image = shot->mutable_image();
      image->set_cols(capture->camera.width);
      image->set_rows(capture->camera.height);
      if (depth) {
        image->set_format(api::Image::FORMAT_RAW);
        image->set_pixel_format(api::Image::PIXEL_FORMAT_DEPTH_U16);
        const cv::Mat& d = capture->view.depth_mm;
        image->set_data(std::string(reinterpret_cast<const char*>(d.data), d.total() * 2));
      } else {
        // As the robot: a visual source without a format is served as JPEG, and the pixel
        // format asked for (RGB unless greyscale) is honoured.
        const api::Image::Format format = wanted.image_format() == api::Image::FORMAT_UNKNOWN
                                              ? api::Image::FORMAT_JPEG
                                              : wanted.image_format();
        if (format != api::Image::FORMAT_JPEG && format != api::Image::FORMAT_RAW) {
          out->set_status(api::ImageResponse::STATUS_UNSUPPORTED_IMAGE_FORMAT_REQUESTED);
          continue;
        }
        const bool grey = wanted.pixel_format() == api::Image::PIXEL_FORMAT_GREYSCALE_U8;
        if (!grey && wanted.pixel_format() != api::Image::PIXEL_FORMAT_UNKNOWN &&
            wanted.pixel_format() != api::Image::PIXEL_FORMAT_RGB_U8) {
          out->set_status(api::ImageResponse::STATUS_UNSUPPORTED_PIXEL_FORMAT_REQUESTED);
          continue;
        }
        cv::Mat pixels;
        if (grey) {
          cv::cvtColor(capture->view.rgb, pixels, cv::COLOR_RGB2GRAY);
        } else {
          pixels = capture->view.rgb;
        }
        image->set_format(format);
        image->set_pixel_format(grey ? api::Image::PIXEL_FORMAT_GREYSCALE_U8
                                     : api::Image::PIXEL_FORMAT_RGB_U8);
        if (format == api::Image::FORMAT_JPEG) {
          std::vector<uint8_t> jpeg;
          cv::Mat encoded = pixels;
          if (!grey) cv::cvtColor(pixels, encoded, cv::COLOR_RGB2BGR);
          const int quality =
              wanted.quality_percent() > 0
                  ? static_cast<int>(std::clamp(wanted.quality_percent(), 1.0, 100.0))
                  : 90;
          cv::imencode(".jpg", encoded, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
          image->set_data(std::string(jpeg.begin(), jpeg.end()));
        } else {
          image->set_data(std::string(reinterpret_cast<const char*>(pixels.data),
                                      pixels.total() * pixels.elemSize()));
        }
      }
      out->set_status(api::ImageResponse::STATUS_OK);
    }
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

class RobotCommandServiceImpl final : public api::RobotCommandService::Service {
 public:
  explicit RobotCommandServiceImpl(Shared* shared) : s_(shared) {}

  grpc::Status RobotCommand(grpc::ServerContext* context, const api::RobotCommandRequest* request,
                            api::RobotCommandResponse* response) override {
    SpotCall call(context, s_, {"robot-command", true, true}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    if (!UseLease(s_->robot, request->lease(), response->mutable_lease_use_result())) {
      response->set_status(api::RobotCommandResponse::STATUS_UNKNOWN);
      response->set_message("the command needs the current body lease");
      return grpc::Status::OK;
    }
    const auto& mobility = request->command().synchronized_command().mobility_command();
    CommandTime time;
    if (mobility.has_se2_trajectory_request()) {
      time = CheckCommandTime(s_, request->clock_identifier(),
                              mobility.se2_trajectory_request().end_time());
      if (RefusedForTime(time, response)) {
        response->set_message(time.verdict == CommandTime::kExpired
                                  ? "se2_trajectory_request.end_time is required and must be "
                                    "later than now on the robot's clock"
                                  : "time sync first: clock_identifier is not a synced clock");
        return grpc::Status::OK;
      }
    }
    absl::StatusOr<Shared::Command> command = Execute(request->command(), time.end_local);
    if (!command.ok()) {
      response->set_status(command.status().code() == absl::StatusCode::kFailedPrecondition
                               ? api::RobotCommandResponse::STATUS_NOT_POWERED_ON
                           : command.status().code() == absl::StatusCode::kUnimplemented
                               ? api::RobotCommandResponse::STATUS_UNSUPPORTED
                               : api::RobotCommandResponse::STATUS_INVALID_REQUEST);
      response->set_message(std::string(command.status().message()));
      return grpc::Status::OK;
    }
    const uint32_t id = s_->next_command++;
    {
      std::lock_guard<std::mutex> lock(s_->mu);
      s_->commands[id] = *command;
      KeepNewestCommands(s_->commands);
    }
    response->set_status(api::RobotCommandResponse::STATUS_OK);
    response->set_robot_command_id(id);
    return grpc::Status::OK;
  }

  grpc::Status RobotCommandFeedback(grpc::ServerContext* context,
                                    const api::RobotCommandFeedbackRequest* request,
                                    api::RobotCommandFeedbackResponse* response) override {
    SpotCall call(context, s_, {"robot-command", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    Shared::Command command;
    {
      std::lock_guard<std::mutex> lock(s_->mu);
      auto it = s_->commands.find(request->robot_command_id());
      if (it == s_->commands.end()) {
        return grpc::Status(grpc::StatusCode::NOT_FOUND,
                            absl::StrCat("unknown robot_command_id ", request->robot_command_id()));
      }
      command = it->second;
    }
    api::RobotCommandFeedback* feedback = response->mutable_feedback();
    // Full-body and synchronized feedback are one oneof, as on the robot; a synchronized command's
    // feedback has one part per part of the command, and only those.
    using C = Shared::Command;
    constexpr auto kProcessing = api::RobotCommandFeedbackStatus::STATUS_PROCESSING;
    if (command.full_body != C::FullBody::kNone) {
      auto* full = feedback->mutable_full_body_feedback();
      if (command.full_body == C::FullBody::kPowerOff) {
        full->mutable_safe_power_off_feedback()->set_status(
            api::SafePowerOffCommand::Feedback::STATUS_POWERED_OFF);
      } else {
        full->mutable_stop_feedback();
      }
      full->set_status(kProcessing);
      return grpc::Status::OK;
    }
    auto* sync = feedback->mutable_synchronized_feedback();
    if (command.mobility != C::Mobility::kNone) {
      auto* mobility = sync->mutable_mobility_command_feedback();
      mobility->set_status(kProcessing);
      switch (command.mobility) {
        case C::Mobility::kStand:
          mobility->mutable_stand_feedback()->set_status(
              api::StandCommand::Feedback::STATUS_IS_STANDING);
          break;
        case C::Mobility::kStop:
          mobility->mutable_stop_feedback();
          break;
        default: {
          const MotionFeedback walk = s_->robot->WalkFeedback(command.motion);
          mobility->mutable_se2_trajectory_feedback()->set_status(
              walk.status == MotionStatus::kReached
                  ? api::SE2TrajectoryCommand::Feedback::STATUS_AT_GOAL
                  : api::SE2TrajectoryCommand::Feedback::STATUS_GOING_TO_GOAL);
          mobility->set_status(walk.status != MotionStatus::kFailed ? kProcessing
                               : walk.failure == MotionFailure::kTimedOut
                                   ? api::RobotCommandFeedbackStatus::STATUS_COMMAND_TIMED_OUT
                               : walk.failure == MotionFailure::kEstopped ||
                                       walk.failure == MotionFailure::kPoweredOff
                                   ? api::RobotCommandFeedbackStatus::STATUS_ROBOT_FROZEN
                                   : api::RobotCommandFeedbackStatus::STATUS_COMMAND_OVERRIDDEN);
        }
      }
    }
    if (command.arm != C::Arm::kNone) {
      auto* arm = sync->mutable_arm_command_feedback();
      arm->set_status(kProcessing);
      if (command.arm == C::Arm::kCartesian) {
        arm->mutable_arm_cartesian_feedback()->set_status(
            api::ArmCartesianCommand::Feedback::STATUS_TRAJECTORY_COMPLETE);
      } else {
        // As the robot: a stow while holding runs as an arm stop and stalls.
        arm->mutable_named_arm_position_feedback()->set_status(
            command.arm == C::Arm::kStalledHolding
                ? api::NamedArmPositionsCommand::Feedback::STATUS_STALLED_HOLDING_ITEM
                : api::NamedArmPositionsCommand::Feedback::STATUS_COMPLETE);
      }
    }
    if (command.gripper != C::Gripper::kNone) {
      auto* gripper = sync->mutable_gripper_command_feedback();
      gripper->set_status(kProcessing);
      // Closing on a held tool: it stops against it and holds it with force.
      gripper->mutable_claw_gripper_feedback()->set_status(
          command.gripper == C::Gripper::kApplyingForce
              ? api::ClawGripperCommand::Feedback::STATUS_APPLYING_FORCE
              : api::ClawGripperCommand::Feedback::STATUS_AT_GOAL);
    }
    return grpc::Status::OK;
  }

 private:
  absl::StatusOr<Shared::Command> Execute(const api::RobotCommand& command, absl::Time end_time) {
    using C = Shared::Command;
    SimRobot* robot = s_->robot;
    C result;
    if (command.has_full_body_command()) {
      const auto& full = command.full_body_command();
      if (full.has_safe_power_off_request()) {
        if (absl::Status s = robot->PowerOff(); !s.ok()) return s;
        result.full_body = C::FullBody::kPowerOff;
        return result;
      }
      if (full.has_stop_request()) {
        absl::StatusOr<uint32_t> walk = robot->WalkTo(robot->body());  // a zero-length walk stops
        if (!walk.ok()) return walk.status();
        result.full_body = C::FullBody::kStop;
        return result;
      }
      return absl::UnimplementedError("only stop and safe power off are simulated");
    }
    if (!command.has_synchronized_command()) return absl::InvalidArgumentError("empty command");
    const auto& sync = command.synchronized_command();
    if (sync.has_mobility_command()) {
      const auto& mobility = sync.mobility_command();
      if (mobility.has_stand_request()) {
        if (absl::Status s = robot->Stand(); !s.ok()) return s;
        result.mobility = C::Mobility::kStand;
      } else if (mobility.has_se2_trajectory_request()) {
        const auto& trajectory = mobility.se2_trajectory_request().trajectory();
        const std::string& frame = mobility.se2_trajectory_request().se2_frame_name();
        if (frame != "odom" && frame != "vision") {
          return absl::InvalidArgumentError(
              absl::StrCat("se2_frame_name must be odom or vision, not \"", frame, "\""));
        }
        if (trajectory.points_size() == 0) return absl::InvalidArgumentError("empty trajectory");
        const api::SE2Pose& goal = trajectory.points(trajectory.points_size() - 1).pose();
        // The goal is where that frame says; the robot walks there in the world.
        absl::StatusOr<uint32_t> walk = robot->WalkTo(
            robot->MapFromFrame(frame == "vision",
                                {goal.position().x(), goal.position().y(), goal.angle()}),
            end_time);
        if (!walk.ok()) return walk.status();
        result.mobility = C::Mobility::kWalk;
        result.motion = *walk;
      } else if (mobility.has_stop_request()) {
        absl::StatusOr<uint32_t> walk = robot->WalkTo(robot->body());
        if (!walk.ok()) return walk.status();
        result.mobility = C::Mobility::kStop;
      } else {
        return absl::UnimplementedError("this mobility command is not simulated");
      }
    }
    if (sync.has_arm_command()) {
      const auto& arm = sync.arm_command();
      if (arm.has_named_arm_position_command()) {
        const auto position = arm.named_arm_position_command().position();
        if (position == api::NamedArmPositionsCommand::POSITIONS_STOW &&
            !robot->Truth().held_object.empty()) {
          result.arm = C::Arm::kStalledHolding;
        } else {
          absl::Status s = position == api::NamedArmPositionsCommand::POSITIONS_STOW ? robot->Stow()
                           : position == api::NamedArmPositionsCommand::POSITIONS_READY
                               ? robot->Ready()
                           : position == api::NamedArmPositionsCommand::POSITIONS_CARRY
                               ? robot->Carry()
                               : absl::InvalidArgumentError("unknown named arm position");
          if (!s.ok()) return s;
          result.arm = C::Arm::kNamed;
        }
      } else if (arm.has_arm_cartesian_command()) {
        absl::Status s = ArmCartesian(arm.arm_cartesian_command());
        if (!s.ok()) return s;
        result.arm = C::Arm::kCartesian;
      } else {
        return absl::UnimplementedError("this arm command is not simulated");
      }
    }
    if (sync.has_gripper_command()) {
      const auto& gripper = sync.gripper_command();
      if (!gripper.has_claw_gripper_command() ||
          gripper.claw_gripper_command().trajectory().points_size() == 0) {
        return absl::InvalidArgumentError(
            "gripper_command needs a claw_gripper_command with at least one trajectory point");
      }
      const auto& points = gripper.claw_gripper_command().trajectory().points();
      // The claw's joint angle: 0 closed, -pi/2 fully open (BD's claw_gripper_open_fraction).
      const double open_fraction = -points[points.size() - 1].point() / (M_PI / 2);
      if (absl::Status s = robot->SetGripper(open_fraction); !s.ok()) return s;
      const GroundTruth truth = robot->Truth();
      result.gripper = !truth.held_object.empty() ? C::Gripper::kApplyingForce : C::Gripper::kAtGoal;
    }
    if (result.mobility == C::Mobility::kNone && result.arm == C::Arm::kNone &&
        result.gripper == C::Gripper::kNone) {
      return absl::InvalidArgumentError("empty synchronized command");
    }
    return result;
  }

  // The last trajectory point: the hand (camera, looking along the tool's x axis) in the body
  // frame (root "body" or "flat_body") or the map (root "odom"/"vision").
  absl::Status ArmCartesian(const api::ArmCartesianCommand::Request& request) {
    const auto& trajectory = request.pose_trajectory_in_task();
    if (trajectory.points_size() == 0) return absl::InvalidArgumentError("empty arm trajectory");
    Se3 root_T_task =
        request.has_root_tform_task() ? spot::PoseFromProto(request.root_tform_task()) : Se3{};
    Se3 root_T_hand =
        root_T_task * spot::PoseFromProto(trajectory.points(trajectory.points_size() - 1).pose());
    const std::string& root = request.root_frame_name();
    Se3 body_T_hand = root_T_hand;
    if (root == "odom") {
      body_T_hand = ToSe3(s_->robot->odom_body()).Inverse() * root_T_hand;
    } else if (root == "vision") {
      body_T_hand = ToSe3(s_->robot->vision_body()).Inverse() * root_T_hand;
    } else if (root != "body" && root != "flat_body" && !root.empty()) {
      // flat_body is the body here: the simulated body never rolls or pitches.
      return absl::InvalidArgumentError(absl::StrCat(
          "root_frame_name must be body, flat_body, odom or vision, not \"", root, "\""));
    }
    const geometry::Vec3 forward = {body_T_hand.Matrix()[0], body_T_hand.Matrix()[3],
                                    body_T_hand.Matrix()[6]};
    const double yaw = std::atan2(forward.y, forward.x);
    const double pitch = std::atan2(-forward.z, std::hypot(forward.x, forward.y));
    return s_->robot->SetHandPose({body_T_hand.t.x, body_T_hand.t.y, body_T_hand.t.z}, yaw, pitch);
  }

  Shared* s_;
};

class ManipulationServiceImpl final : public api::ManipulationApiService::Service {
 public:
  explicit ManipulationServiceImpl(Shared* shared) : s_(shared) {}
  grpc::Status ManipulationApi(grpc::ServerContext* context,
                               const api::ManipulationApiRequest* request,
                               api::ManipulationApiResponse* response) override {
    SpotCall call(context, s_, {"manipulation", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    if (!UseLease(s_->robot, request->lease(), response->mutable_lease_use_result())) {
      return grpc::Status::OK;
    }
    if (!request->has_pick_object_in_image()) {
      return grpc::Status(grpc::StatusCode::UNIMPLEMENTED,
                          "only pick_object_in_image is simulated");
    }
    // As the robot: the ray is the request's — its camera model, and the camera's pose in the
    // snapshot sent along (in odometry, which the robot relates to where it stands now).
    const api::PickObjectInImage& pick = request->pick_object_in_image();
    absl::StatusOr<Se3> odom_T_camera = spot::FrameTreeTransform(
        pick.transforms_snapshot_for_camera(), "odom", pick.frame_name_image_sensor());
    if (!odom_T_camera.ok() || !pick.camera_model().has_intrinsics()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "pick_object_in_image needs camera_model and a "
                          "transforms_snapshot_for_camera relating odom to "
                          "frame_name_image_sensor");
    }
    const Se3 map_T_odom = ToSe3(s_->robot->body()) * ToSe3(s_->robot->odom_body()).Inverse();
    const Se3 map_T_camera = map_T_odom * *odom_T_camera;
    Capture ray;
    ray.camera = s_->robot->hand_camera();  // its resolution; the intrinsics are the request's
    const auto& intrinsics = pick.camera_model().intrinsics();
    ray.camera.fx = intrinsics.focal_length().x();
    ray.camera.fy = intrinsics.focal_length().y();
    ray.camera.cx = intrinsics.principal_point().x();
    ray.camera.cy = intrinsics.principal_point().y();
    ray.camera_pose.position = {map_T_camera.t.x, map_T_camera.t.y, map_T_camera.t.z};
    ray.camera_pose.rotation = map_T_camera.Matrix();
    absl::StatusOr<uint32_t> id =
        s_->robot->PickAtPixel(ray, pick.pixel_xy().x(), pick.pixel_xy().y());
    if (!id.ok()) return runtime::ToGrpcStatus(id.status());
    response->set_manipulation_cmd_id(static_cast<int32_t>(*id));
    return grpc::Status::OK;
  }
  grpc::Status ManipulationApiFeedback(grpc::ServerContext* context,
                                       const api::ManipulationApiFeedbackRequest* request,
                                       api::ManipulationApiFeedbackResponse* response) override {
    SpotCall call(context, s_, {"manipulation", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    const MotionFeedback grasp =
        s_->robot->PickFeedback(static_cast<uint32_t>(request->manipulation_cmd_id()));
    response->set_manipulation_cmd_id(request->manipulation_cmd_id());
    response->set_current_state(grasp.status == MotionStatus::kReached
                                    ? api::MANIP_STATE_GRASP_SUCCEEDED
                                    : api::MANIP_STATE_GRASP_FAILED);
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

class GraphNavServiceImpl final : public gn::GraphNavService::Service {
 public:
  explicit GraphNavServiceImpl(Shared* shared) : s_(shared) {}

  grpc::Status SetLocalization(grpc::ServerContext* context,
                               const gn::SetLocalizationRequest* request,
                               gn::SetLocalizationResponse* response) override {
    SpotCall call(context, s_, {"graph-nav-service", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    absl::Status localized;
    switch (request->fiducial_init()) {
      case gn::SetLocalizationRequest::FIDUCIAL_INIT_NEAREST:
      case gn::SetLocalizationRequest::FIDUCIAL_INIT_NEAREST_AT_TARGET:
      case gn::SetLocalizationRequest::FIDUCIAL_INIT_SPECIFIC:
        // GraphNav ties the fiducial's pose to odometry's at the same instant.
        if (!request->has_ko_tform_body()) {
          response->set_status(gn::SetLocalizationResponse::STATUS_FAILED);
          response->set_error_report("ko_tform_body (odom_tform_body now) is required");
          return grpc::Status::OK;
        }
        localized = s_->robot->LocalizeAtFiducial();
        if (!localized.ok()) {
          response->set_status(gn::SetLocalizationResponse::STATUS_NO_MATCHING_FIDUCIAL);
          response->set_error_report(std::string(localized.message()));
          return grpc::Status::OK;
        }
        break;
      case gn::SetLocalizationRequest::FIDUCIAL_INIT_NO_FIDUCIAL: {
        const std::string& guess = request->initial_guess().waypoint_id();
        localized = s_->robot->LocalizeNear(
            guess, request->max_distance() > 0 ? request->max_distance() : 1.0);
        if (!localized.ok()) {
          response->set_status(localized.code() == absl::StatusCode::kNotFound
                                   ? gn::SetLocalizationResponse::STATUS_UNKNOWN_WAYPOINT
                                   : gn::SetLocalizationResponse::STATUS_FAILED);
          response->set_error_report(std::string(localized.message()));
          return grpc::Status::OK;
        }
        break;
      }
      default:
        // "FIDUCIAL_INIT_UNKNOWN is a programming error" (SPOT_API.md).
        response->mutable_header()->mutable_error()->set_code(
            api::CommonError::CODE_INVALID_REQUEST);
        response->mutable_header()->mutable_error()->set_message("fiducial_init must be set");
        return grpc::Status::OK;
    }
    Localize(response->mutable_localization());
    response->set_status(gn::SetLocalizationResponse::STATUS_OK);
    return grpc::Status::OK;
  }

  grpc::Status GetLocalizationState(grpc::ServerContext* context,
                                    const gn::GetLocalizationStateRequest* request,
                                    gn::GetLocalizationStateResponse* response) override {
    SpotCall call(context, s_, {"graph-nav-service", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    Localize(response->mutable_localization());
    FrameTree(s_->robot, nullptr,
              response->mutable_robot_kinematics()->mutable_transforms_snapshot());
    return grpc::Status::OK;
  }

  grpc::Status NavigateTo(grpc::ServerContext* context, const gn::NavigateToRequest* request,
                          gn::NavigateToResponse* response) override {
    SpotCall call(context, s_, {"graph-nav-service", true, true}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    bool leased = false;
    for (const api::Lease& lease : request->leases()) {
      leased |= UseLease(s_->robot, lease, response->add_lease_use_results());
    }
    if (!leased) {
      response->set_status(gn::NavigateToResponse::STATUS_UNKNOWN);
      return grpc::Status::OK;
    }
    const CommandTime time =
        CheckCommandTime(s_, request->clock_identifier(), request->end_time());
    if (RefusedForTime(time, response)) return grpc::Status::OK;
    if (request->command_id() != 0) {
      // Continuing a command: the robot keeps going until the renewed end time; one that is not
      // going any more (unknown, timed out, stopped) cannot be renewed.
      if (!s_->robot->RenewMotion(request->command_id(), time.end_local).ok()) {
        response->set_status(gn::NavigateToResponse::STATUS_UNRECOGNIZED_COMMAND);
        return grpc::Status::OK;
      }
      response->set_status(gn::NavigateToResponse::STATUS_OK);
      response->set_command_id(request->command_id());
      return grpc::Status::OK;
    }
    if (!s_->robot->localized()) {
      response->set_status(gn::NavigateToResponse::STATUS_NOT_LOCALIZED_TO_MAP);
      return grpc::Status::OK;
    }
    absl::StatusOr<uint32_t> id =
        s_->robot->NavigateTo(request->destination_waypoint_id(), time.end_local);
    if (!id.ok()) {
      response->set_status(NavigateRefusal(id.status()));
      if (id.status().code() == absl::StatusCode::kNotFound) {
        response->add_error_waypoint_ids(request->destination_waypoint_id());
      }
      return grpc::Status::OK;
    }
    response->set_status(gn::NavigateToResponse::STATUS_OK);
    response->set_command_id(*id);
    return grpc::Status::OK;
  }

  grpc::Status NavigationFeedback(grpc::ServerContext* context,
                                  const gn::NavigationFeedbackRequest* request,
                                  gn::NavigationFeedbackResponse* response) override {
    SpotCall call(context, s_, {"graph-nav-service", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    const MotionFeedback feedback = s_->robot->NavigationFeedback(request->command_id());
    response->set_command_id(request->command_id());
    response->set_remaining_route_length(feedback.remaining_m);
    for (const std::string& w : feedback.remaining_route) {
      response->mutable_remaining_route()->add_waypoint_id(w);
    }
    switch (feedback.status) {
      case MotionStatus::kInProgress:
        response->set_status(gn::NavigationFeedbackResponse::STATUS_FOLLOWING_ROUTE);
        break;
      case MotionStatus::kReached:
        response->set_status(gn::NavigationFeedbackResponse::STATUS_REACHED_GOAL);
        break;
      case MotionStatus::kFailed:
        response->set_status(NavigationFailure(feedback.failure));
        break;
    }
    return grpc::Status::OK;
  }

  grpc::Status DownloadGraph(grpc::ServerContext* context, const gn::DownloadGraphRequest* request,
                             gn::DownloadGraphResponse* response) override {
    SpotCall call(context, s_, {"graph-nav-service", true, false}, *request, response);
    if (!call.admitted().ok()) return call.admitted();
    const world::World& world = s_->robot->world();
    std::map<std::string, Se3> ko_T_waypoint;
    for (const world::Waypoint& w : world.waypoints) {
      gn::Waypoint* out = response->mutable_graph()->add_waypoints();
      out->set_id(w.id);
      out->mutable_annotations()->set_name(w.room.empty() ? w.id
                                                          : absl::StrCat(w.id, " (", w.room, ")"));
      ko_T_waypoint[w.id] = Se3::FromYaw(w.x, w.y, 0, 0);
      spot::PoseToProto(ko_T_waypoint[w.id].Inverse(), out->mutable_waypoint_tform_ko());
    }
    for (const world::Edge& e : world.edges) {
      gn::Edge* out = response->mutable_graph()->add_edges();
      out->mutable_id()->set_from_waypoint(e.from);
      out->mutable_id()->set_to_waypoint(e.to);
      spot::PoseToProto(ko_T_waypoint[e.from].Inverse() * ko_T_waypoint[e.to],
                        out->mutable_from_tform_to());
      if (e.length.has_value()) out->mutable_annotations()->mutable_cost()->set_value(*e.length);
    }
    return grpc::Status::OK;
  }

 private:
  // Where GraphNav places the robot on the map: empty until it is localized. GraphNav localizes
  // against the map itself, so (unlike odometry) it does not drift.
  void Localize(gn::Localization* localization) {
    *localization->mutable_timestamp() = RobotNow(s_);
    if (!s_->robot->localized()) return;
    const std::string waypoint = s_->robot->current_waypoint();
    localization->set_waypoint_id(waypoint);
    const Se3 seed_T_body = ToSe3(s_->robot->body());
    spot::PoseToProto(seed_T_body, localization->mutable_seed_tform_body());
    for (const world::Waypoint& w : s_->robot->world().waypoints) {
      if (w.id != waypoint) continue;
      spot::PoseToProto(Se3::FromYaw(w.x, w.y, 0, 0).Inverse() * seed_T_body,
                        localization->mutable_waypoint_tform_body());
    }
  }
  Shared* s_;
};

class SimControlImpl final : public v1::SimControl::Service {
 public:
  explicit SimControlImpl(Shared* shared) : s_(shared) {}
  runtime::AccessGate* gate_ = nullptr;  // not owned; none: open
  grpc::Status Reset(grpc::ServerContext* context, const v1::ResetRequest* request,
                     v1::ResetResponse* response) override {
    if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
    std::optional<world::World> world;
    if (!request->world_json().empty()) {
      absl::StatusOr<world::World> parsed = world::ParseWorld(request->world_json());
      if (!parsed.ok()) return runtime::ToGrpcStatus(parsed.status());
      world = *std::move(parsed);
    }
    absl::Status status =
        s_->robot->Reset(std::move(world), request->seed(), request->start_waypoint_id());
    if (!status.ok()) return runtime::ToGrpcStatus(status);
    response->set_world_name(s_->robot->world().name);
    response->set_waypoint_count(static_cast<int>(s_->robot->world().waypoints.size()));
    response->set_object_count(static_cast<int>(s_->robot->Truth().objects.size()));
    return grpc::Status::OK;
  }
  grpc::Status SetTimeScale(grpc::ServerContext* context, const v1::SetTimeScaleRequest* request,
                            v1::SetTimeScaleResponse*) override {
    if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
    return runtime::ToGrpcStatus(s_->robot->SetTimeScale(request->time_scale(), request->pace_looks()));
  }
  grpc::Status PlaceObject(grpc::ServerContext* context, const v1::PlaceObjectRequest* request,
                           v1::PlaceObjectResponse*) override {
    if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
    return runtime::ToGrpcStatus(s_->robot->PlaceObject(
        {request->label(),
         request->waypoint_id(),
         {request->position().x(), request->position().y(), request->position().z()},
         request->marker_id()}));
  }
  grpc::Status RemoveObject(grpc::ServerContext* context, const v1::RemoveObjectRequest* request,
                            v1::RemoveObjectResponse* response) override {
    if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
    absl::StatusOr<int> removed = s_->robot->RemoveObject(request->label());
    if (!removed.ok()) return runtime::ToGrpcStatus(removed.status());
    response->set_removed(*removed);
    return grpc::Status::OK;
  }
  grpc::Status SetFaults(grpc::ServerContext* context, const v1::SetFaultsRequest* request,
                         v1::SetFaultsResponse*) override {
    if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
    for (double rate : {request->navigation_failure_rate(), request->image_error_rate()}) {
      if (!(rate >= 0 && rate <= 1)) {
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "rates must be within [0, 1]");
      }
    }
    if (request->added_latency_ms() < 0 || request->added_latency_ms() > 60000) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "added_latency_ms must be within 0..60000");
    }
    if (request->has_grasp_success_rate() &&
        !(request->grasp_success_rate() >= 0 && request->grasp_success_rate() <= 1)) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "grasp_success_rate must be within [0, 1]");
    }
    SimConfig::Misreading misreading = s_->robot->misreading();
    if (request->has_false_detection_rate())
      misreading.false_detection_rate = request->false_detection_rate();
    if (request->has_lookalike_rate()) misreading.lookalike_rate = request->lookalike_rate();
    if (request->has_image_noise()) misreading.image_noise = request->image_noise();
    if (absl::Status s = s_->robot->SetMisreading(misreading); !s.ok())
      return runtime::ToGrpcStatus(s);
    SimFaults faults;
    faults.navigation_failure_rate = request->navigation_failure_rate();
    faults.image_error_rate = request->image_error_rate();
    faults.added_latency_ms = request->added_latency_ms();
    faults.estop = request->estop();
    s_->robot->SetFaults(faults, request->has_grasp_success_rate()
                                     ? std::optional<double>(request->grasp_success_rate())
                                     : std::nullopt);
    if (request->revoke_lease()) s_->robot->access().RevokeLease();
    if (request->lose_localization()) s_->robot->LoseLocalization();
    return grpc::Status::OK;
  }
  grpc::Status GetGroundTruth(grpc::ServerContext* context, const v1::GetGroundTruthRequest*,
                              v1::GetGroundTruthResponse* response) override {
    if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
    const GroundTruth truth = s_->robot->Truth();
    auto* pose = response->mutable_robot_pose();
    pose->set_frame("map");
    pose->mutable_position()->set_x(truth.body.x);
    pose->mutable_position()->set_y(truth.body.y);
    pose->mutable_rotation()->set_w(std::cos(truth.body.yaw / 2));
    pose->mutable_rotation()->set_z(std::sin(truth.body.yaw / 2));
    response->set_robot_waypoint_id(truth.waypoint_id);
    response->set_odometer(truth.odometer_m);
    response->set_clock_seconds(truth.clock_seconds);
    response->set_held_object(truth.held_object);
    response->set_motors_on(truth.motors_on);
    for (const SimObject& o : truth.objects) {
      v1::SimObject* out = response->add_objects();
      out->set_label(o.label);
      out->set_waypoint_id(o.waypoint_id);
      out->mutable_position()->set_x(o.position.x);
      out->mutable_position()->set_y(o.position.y);
      out->mutable_position()->set_z(o.position.z);
      out->set_marker_id(o.marker_id);
    }
    return grpc::Status::OK;
  }
  grpc::Status Reboot(grpc::ServerContext* context, const v1::RebootRequest*,
                      v1::RebootResponse*) override {
    if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
    s_->robot->Reboot();
    return grpc::Status::OK;
  }

 private:
  Shared* s_;
};

}  // namespace

struct SimServices::Impl {
  Impl(SimRobot* robot, bool check_authority)
      : shared(robot, check_authority),
        auth(&shared),
        robot_id(&shared),
        directory(&shared),
        time_sync(&shared),
        lease(&shared),
        estop(&shared),
        power(&shared),
        robot_state(&shared),
        image(&shared),
        robot_command(&shared),
        manipulation(&shared),
        graph_nav(&shared),
        sim_control(&shared) {}
  Shared shared;
  AuthServiceImpl auth;
  RobotIdServiceImpl robot_id;
  DirectoryServiceImpl directory;
  TimeSyncServiceImpl time_sync;
  LeaseServiceImpl lease;
  EstopServiceImpl estop;
  PowerServiceImpl power;
  RobotStateServiceImpl robot_state;
  ImageServiceImpl image;
  RobotCommandServiceImpl robot_command;
  ManipulationServiceImpl manipulation;
  GraphNavServiceImpl graph_nav;
  SimControlImpl sim_control;
  bool sim_control_enabled = false;
};

SimServices::SimServices(SimRobot* robot, bool check_authority)
    : impl_(std::make_unique<Impl>(robot, check_authority)) {}
SimServices::~SimServices() = default;

std::vector<runtime::ServiceRegistration> SimServices::Registrations() {
  using runtime::ServiceOf;
  std::vector<runtime::ServiceRegistration> services = {
          ServiceOf<api::AuthService>(&impl_->auth),
          ServiceOf<api::RobotIdService>(&impl_->robot_id),
          ServiceOf<api::DirectoryService>(&impl_->directory),
          ServiceOf<api::TimeSyncService>(&impl_->time_sync),
          ServiceOf<api::LeaseService>(&impl_->lease),
          ServiceOf<api::EstopService>(&impl_->estop),
          ServiceOf<api::PowerService>(&impl_->power),
          ServiceOf<api::RobotStateService>(&impl_->robot_state),
          ServiceOf<api::ImageService>(&impl_->image),
          ServiceOf<api::RobotCommandService>(&impl_->robot_command),
          ServiceOf<api::ManipulationApiService>(&impl_->manipulation),
          ServiceOf<gn::GraphNavService>(&impl_->graph_nav)};
  if (impl_->sim_control_enabled) services.push_back(ServiceOf<v1::SimControl>(&impl_->sim_control));
  return services;
}

void SimServices::EnableSimControl(runtime::AccessGate* gate) {
  impl_->sim_control_enabled = true;
  impl_->sim_control.gate_ = gate;
}

}  // namespace losae::sim
