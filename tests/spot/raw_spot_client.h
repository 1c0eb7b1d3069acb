// A Spot API client as bare as BD's examples, for tests that follow the SDK's documented call
// sequences (SPOT_API.md) against the simulator: a token, a synced clock (or not), the body
// lease, an estop endpoint with its keep-alive, and requests written by hand.
#ifndef LOSAE_TESTS_SPOT_RAW_SPOT_CLIENT_H_
#define LOSAE_TESTS_SPOT_RAW_SPOT_CLIENT_H_

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "absl/time/clock.h"
#include "bosdyn/api/auth.grpc.pb.h"
#include "bosdyn/api/estop.grpc.pb.h"
#include "bosdyn/api/graph_nav/graph_nav.grpc.pb.h"
#include "bosdyn/api/lease.grpc.pb.h"
#include "bosdyn/api/power.grpc.pb.h"
#include "bosdyn/api/robot_command.grpc.pb.h"
#include "bosdyn/api/robot_state.grpc.pb.h"
#include "bosdyn/api/time_sync.grpc.pb.h"
#include "google/protobuf/util/time_util.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"

namespace losae::spot {

class RawSpotClient {
 public:
  // `acquire_lease`: the body lease, as the SDK's must_acquire (the estop needs none).
  explicit RawSpotClient(const std::string& address, const std::string& client_name = "raw",
                         bool acquire_lease = true)
      : address_(address), client_name_(client_name) {
    auto auth = bosdyn::api::AuthService::NewStub(Channel("auth.spot.robot"));
    grpc::ClientContext auth_context;
    bosdyn::api::GetAuthTokenRequest login;
    login.set_username("operator");
    login.set_password("s3cret-robot-pass");
    bosdyn::api::GetAuthTokenResponse token;
    EXPECT_TRUE(auth->GetAuthToken(&auth_context, login, &token).ok());
    token_ = token.token();
    leases_ = bosdyn::api::LeaseService::NewStub(Channel("api.spot.robot"));
    if (acquire_lease) {
      bosdyn::api::AcquireLeaseResponse acquired = AcquireLease();
      EXPECT_EQ(acquired.status(), bosdyn::api::AcquireLeaseResponse::STATUS_OK);
      lease_ = acquired.lease();
    }
    graph_nav_ = bosdyn::api::graph_nav::GraphNavService::NewStub(Channel("graph-nav.spot.robot"));
    estop_ = bosdyn::api::EstopService::NewStub(Channel("estop.spot.robot"));
    power_ = bosdyn::api::PowerService::NewStub(Channel("power.spot.robot"));
    command_ = bosdyn::api::RobotCommandService::NewStub(Channel("command.spot.robot"));
    state_ = bosdyn::api::RobotStateService::NewStub(Channel("robot-state.spot.robot"));
  }
  ~RawSpotClient() { StopEstopKeepAlive(); }

  // The robot routes by :authority: each service on its own.
  std::shared_ptr<grpc::Channel> Channel(const std::string& authority) {
    grpc::ChannelArguments args;
    args.SetString(GRPC_ARG_DEFAULT_AUTHORITY, authority);
    return grpc::CreateCustomChannel(address_, grpc::InsecureChannelCredentials(), args);
  }
  const bosdyn::api::Lease& lease() const { return lease_; }
  std::unique_ptr<grpc::ClientContext> Context() {
    auto context = std::make_unique<grpc::ClientContext>();
    context->AddMetadata("authorization", "Bearer " + token_);
    context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return context;
  }
  template <typename Request>
  Request WithHeader(Request request) {
    request.mutable_header()->set_client_name(client_name_);
    return request;
  }

  bosdyn::api::AcquireLeaseResponse AcquireLease(const std::string& resource = "body") {
    bosdyn::api::AcquireLeaseRequest acquire;
    acquire.set_resource(resource);
    bosdyn::api::AcquireLeaseResponse acquired;
    auto context = Context();
    EXPECT_TRUE(leases_->AcquireLease(context.get(), WithHeader(acquire), &acquired).ok());
    return acquired;
  }
  bosdyn::api::ListLeasesResponse ListLeases() {
    bosdyn::api::ListLeasesResponse listed;
    auto context = Context();
    EXPECT_TRUE(leases_->ListLeases(context.get(), {}, &listed).ok());
    return listed;
  }

  // Time sync rounds as BD's TimeSyncEndpoint runs them; returns the clock id, and the skew the
  // robot estimated (robot = client + skew).
  std::string SyncClock(absl::Duration* skew = nullptr) {
    auto time_sync = bosdyn::api::TimeSyncService::NewStub(Channel("time-sync.spot.robot"));
    bosdyn::api::TimeSyncUpdateRequest request;
    bosdyn::api::TimeSyncUpdateResponse response;
    using google::protobuf::util::TimeUtil;
    for (int round = 0; round < 5; ++round) {
      const auto sent = TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(absl::Now()));
      auto context = Context();
      EXPECT_TRUE(time_sync->TimeSyncUpdate(context.get(), request, &response).ok());
      request.set_clock_identifier(response.clock_identifier());
      auto* trip = request.mutable_previous_round_trip();
      *trip->mutable_client_tx() = sent;
      *trip->mutable_server_rx() = response.header().request_received_timestamp();
      *trip->mutable_server_tx() = response.header().response_timestamp();
      *trip->mutable_client_rx() = TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(absl::Now()));
    }
    if (skew != nullptr) {
      *skew = absl::Nanoseconds(
          TimeUtil::DurationToNanoseconds(response.state().best_estimate().clock_skew()));
    }
    clock_ = response.clock_identifier();
    return clock_;
  }
  // `local` on the robot's clock, given the skew (zero: not corrected).
  static google::protobuf::Timestamp RobotTime(absl::Time local, absl::Duration skew) {
    return google::protobuf::util::TimeUtil::NanosecondsToTimestamp(
        absl::ToUnixNanos(local + skew));
  }

  bosdyn::api::graph_nav::NavigateToResponse NavigateTo(
      const std::string& waypoint, const std::string& clock, absl::Duration end_in,
      uint32_t command_id = 0, absl::Duration skew = absl::ZeroDuration()) {
    bosdyn::api::graph_nav::NavigateToRequest request;
    *request.add_leases() = lease_;
    request.set_destination_waypoint_id(waypoint);
    request.set_clock_identifier(clock);
    request.set_command_id(command_id);
    *request.mutable_end_time() = RobotTime(absl::Now() + end_in, skew);
    bosdyn::api::graph_nav::NavigateToResponse response;
    auto context = Context();
    EXPECT_TRUE(graph_nav_->NavigateTo(context.get(), WithHeader(request), &response).ok());
    return response;
  }
  bosdyn::api::graph_nav::NavigationFeedbackResponse Feedback(uint32_t command_id) {
    bosdyn::api::graph_nav::NavigationFeedbackRequest request;
    request.set_command_id(command_id);
    bosdyn::api::graph_nav::NavigationFeedbackResponse response;
    auto context = Context();
    EXPECT_TRUE(graph_nav_->NavigationFeedback(context.get(), request, &response).ok());
    return response;
  }
  void Localize() {
    bosdyn::api::graph_nav::SetLocalizationRequest request;
    request.set_fiducial_init(
        bosdyn::api::graph_nav::SetLocalizationRequest::FIDUCIAL_INIT_NEAREST);
    request.mutable_ko_tform_body();
    bosdyn::api::graph_nav::SetLocalizationResponse response;
    auto context = Context();
    EXPECT_TRUE(graph_nav_->SetLocalization(context.get(), request, &response).ok());
    EXPECT_EQ(response.status(), bosdyn::api::graph_nav::SetLocalizationResponse::STATUS_OK)
        << response.error_report();
  }

  // BD's EstopEndpoint.force_simple_setup(): one PDB_rooted endpoint replaces the configuration,
  // registers, and checks in at CUT (seeding the challenge) then NONE.
  bosdyn::api::EstopCheckInResponse::Status BecomeEstopEndpoint(absl::Duration timeout) {
    namespace api = bosdyn::api;
    api::GetEstopConfigResponse active;
    {
      auto context = Context();
      EXPECT_TRUE(estop_->GetEstopConfig(context.get(), WithHeader(api::GetEstopConfigRequest()),
                                         &active)
                      .ok());
    }
    api::SetEstopConfigRequest set;
    set.set_target_config_id(active.active_config().unique_id());
    api::EstopEndpoint* mine = set.mutable_config()->add_endpoints();
    mine->set_role("PDB_rooted");
    mine->set_name(client_name_);
    *mine->mutable_timeout() = google::protobuf::util::TimeUtil::NanosecondsToDuration(
        absl::ToInt64Nanoseconds(timeout));
    api::SetEstopConfigResponse configured;
    {
      auto context = Context();
      EXPECT_TRUE(estop_->SetEstopConfig(context.get(), WithHeader(set), &configured).ok());
    }
    last_set_config_status_ = configured.status();
    if (configured.status() != api::SetEstopConfigResponse::STATUS_SUCCESS)
      return api::EstopCheckInResponse::STATUS_UNKNOWN;
    api::RegisterEstopEndpointRequest registration;
    registration.set_target_config_id(configured.active_config().unique_id());
    registration.mutable_target_endpoint()->set_role("PDB_rooted");
    *registration.mutable_new_endpoint() = configured.active_config().endpoints(0);
    api::RegisterEstopEndpointResponse registered;
    {
      auto context = Context();
      EXPECT_TRUE(
          estop_->RegisterEstopEndpoint(context.get(), WithHeader(registration), &registered)
              .ok());
    }
    EXPECT_EQ(registered.status(), api::RegisterEstopEndpointResponse::STATUS_SUCCESS);
    endpoint_ = registered.new_endpoint();
    EXPECT_FALSE(endpoint_.unique_id().empty());
    EXPECT_EQ(CheckIn(api::ESTOP_LEVEL_CUT),
              api::EstopCheckInResponse::STATUS_INCORRECT_CHALLENGE_RESPONSE);
    return CheckIn(api::ESTOP_LEVEL_NONE);
  }
  bosdyn::api::SetEstopConfigResponse::Status last_set_config_status() const {
    return last_set_config_status_;
  }
  bosdyn::api::EstopCheckInResponse::Status CheckIn(bosdyn::api::EstopStopLevel level) {
    bosdyn::api::EstopCheckInRequest request;
    *request.mutable_endpoint() = endpoint_;
    request.set_challenge(challenge_);
    request.set_response(~challenge_);
    request.set_stop_level(level);
    bosdyn::api::EstopCheckInResponse response;
    auto context = Context();
    if (!estop_->EstopCheckIn(context.get(), WithHeader(request), &response).ok())
      return bosdyn::api::EstopCheckInResponse::STATUS_UNKNOWN;
    challenge_ = response.challenge();
    return response.status();
  }
  // BD's EstopKeepAlive: a check-in at NONE every timeout / 3 until stopped.
  void StartEstopKeepAlive(absl::Duration timeout) {
    StopEstopKeepAlive();
    keep_alive_stop_ = false;
    keep_alive_ = std::thread([this, timeout] {
      while (!keep_alive_stop_) {
        CheckIn(bosdyn::api::ESTOP_LEVEL_NONE);
        last_check_in_ = absl::Now();
        absl::SleepFor(timeout / 3);
      }
    });
  }
  // Returns when the last check-in was made.
  absl::Time StopEstopKeepAlive() {
    keep_alive_stop_ = true;
    if (keep_alive_.joinable()) keep_alive_.join();
    return last_check_in_;
  }
  bosdyn::api::EstopSystemStatus EstopStatus() {
    bosdyn::api::GetEstopSystemStatusResponse response;
    auto context = Context();
    EXPECT_TRUE(estop_->GetEstopSystemStatus(context.get(), {}, &response).ok());
    return response.status();
  }

  // power_on_motors as BD's power.py: PowerCommand, then its feedback.
  std::pair<bosdyn::api::PowerCommandStatus, bosdyn::api::PowerCommandStatus> PowerOn() {
    bosdyn::api::PowerCommandRequest request;
    *request.mutable_lease() = lease_;
    request.set_request(bosdyn::api::PowerCommandRequest::REQUEST_ON_MOTORS);
    bosdyn::api::PowerCommandResponse response;
    {
      auto context = Context();
      EXPECT_TRUE(power_->PowerCommand(context.get(), WithHeader(request), &response).ok());
    }
    bosdyn::api::PowerCommandFeedbackRequest feedback_request;
    feedback_request.set_power_command_id(response.power_command_id());
    bosdyn::api::PowerCommandFeedbackResponse feedback;
    auto context = Context();
    EXPECT_TRUE(power_->PowerCommandFeedback(context.get(), feedback_request, &feedback).ok());
    return {response.status(), feedback.status()};
  }
  bosdyn::api::RobotState State() {
    bosdyn::api::RobotStateResponse response;
    auto context = Context();
    EXPECT_TRUE(state_->GetRobotState(context.get(), {}, &response).ok());
    return response.robot_state();
  }
  // A RobotCommand with the body lease and this client's clock; its response.
  bosdyn::api::RobotCommandResponse Command(const bosdyn::api::RobotCommand& command,
                                            const bosdyn::api::Lease* lease = nullptr) {
    bosdyn::api::RobotCommandRequest request;
    *request.mutable_lease() = lease != nullptr ? *lease : lease_;
    *request.mutable_command() = command;
    request.set_clock_identifier(clock_);
    bosdyn::api::RobotCommandResponse response;
    auto context = Context();
    EXPECT_TRUE(command_->RobotCommand(context.get(), WithHeader(request), &response).ok());
    return response;
  }
  bosdyn::api::RobotCommandFeedback CommandFeedback(uint32_t id) {
    bosdyn::api::RobotCommandFeedbackRequest request;
    request.set_robot_command_id(id);
    bosdyn::api::RobotCommandFeedbackResponse response;
    auto context = Context();
    EXPECT_TRUE(command_->RobotCommandFeedback(context.get(), request, &response).ok());
    return response.feedback();
  }

  // Estop endpoint kept alive, motors on, standing, localized: ready to walk.
  void ReadyToWalk(absl::Duration estop_timeout = absl::Seconds(3)) {
    ASSERT_EQ(BecomeEstopEndpoint(estop_timeout), bosdyn::api::EstopCheckInResponse::STATUS_OK);
    StartEstopKeepAlive(estop_timeout);
    ASSERT_EQ(PowerOn().first, bosdyn::api::STATUS_SUCCESS);
    bosdyn::api::RobotCommand stand;
    stand.mutable_synchronized_command()->mutable_mobility_command()->mutable_stand_request();
    ASSERT_EQ(Command(stand).status(), bosdyn::api::RobotCommandResponse::STATUS_OK);
    Localize();
  }

 private:
  std::string address_;
  std::string client_name_;
  std::string token_;
  std::string clock_;
  bosdyn::api::Lease lease_;
  std::unique_ptr<bosdyn::api::LeaseService::Stub> leases_;
  std::unique_ptr<bosdyn::api::graph_nav::GraphNavService::Stub> graph_nav_;
  std::unique_ptr<bosdyn::api::EstopService::Stub> estop_;
  std::unique_ptr<bosdyn::api::PowerService::Stub> power_;
  std::unique_ptr<bosdyn::api::RobotCommandService::Stub> command_;
  std::unique_ptr<bosdyn::api::RobotStateService::Stub> state_;
  bosdyn::api::EstopEndpoint endpoint_;
  uint64_t challenge_ = 0;
  bosdyn::api::SetEstopConfigResponse::Status last_set_config_status_{};
  std::thread keep_alive_;
  std::atomic<bool> keep_alive_stop_{true};
  std::atomic<absl::Time> last_check_in_{absl::InfinitePast()};
};

}  // namespace losae::spot

#endif  // LOSAE_TESTS_SPOT_RAW_SPOT_CLIENT_H_
