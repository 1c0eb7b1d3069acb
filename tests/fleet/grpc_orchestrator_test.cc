// The fleet's client of a robot's orchestrator, against a real gRPC server on loopback that
// answers UNAVAILABLE a few times (an orchestrator restarting, the farm network dropping): its
// unary calls try again, its refusals are the answer, and a robot that stays away is unreachable.
#include <atomic>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server.h"
#include "grpcpp/server_builder.h"
#include "gtest/gtest.h"
#include "losae/v1/orchestrator.grpc.pb.h"
#include "services/fleet/core/fleet_clients.h"

namespace losae::fleet {
namespace {

using ::testing::HasSubstr;

class FlakyOrchestrator final : public v1::SearchOrchestrator::Service {
 public:
  std::atomic<int> unavailable_left{0};
  std::atomic<int> calls{0};

  grpc::Status GetFarm(grpc::ServerContext*, const v1::GetFarmRequest*,
                       v1::GetFarmResponse* response) override {
    ++calls;
    if (unavailable_left.fetch_sub(1) > 0)
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "the orchestrator is restarting");
    response->mutable_map()->add_waypoints()->set_id("w0");
    return grpc::Status::OK;
  }
  grpc::Status GetEpisode(grpc::ServerContext*, const v1::GetEpisodeRequest* request,
                          v1::Episode*) override {
    ++calls;
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        absl::StrCat("no episode \"", request->episode_id(), "\""));
  }
};

class GrpcOrchestratorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port, 0);
    OrchestratorClientConfig config;
    config.channel.address = absl::StrCat("127.0.0.1:", port);
    config.first_backoff = absl::Milliseconds(10);
    absl::StatusOr<std::unique_ptr<RobotOrchestrator>> made = MakeGrpcRobotOrchestrator(config);
    ASSERT_TRUE(made.ok()) << made.status();
    client_ = *std::move(made);
  }
  void TearDown() override {
    if (server_ != nullptr) server_->Shutdown();
  }

  FlakyOrchestrator service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<RobotOrchestrator> client_;
};

TEST_F(GrpcOrchestratorTest, AUnaryCallOutlastsAShortOutage) {
  service_.unavailable_left = 2;
  absl::StatusOr<v1::GetFarmResponse> farm = client_->GetFarm();
  ASSERT_TRUE(farm.ok()) << farm.status();
  EXPECT_EQ(farm->map().waypoints(0).id(), "w0");
  EXPECT_EQ(service_.calls, 3);
}

TEST_F(GrpcOrchestratorTest, AnOrchestratorThatStaysAwayIsUnavailableAfterTheAttempts) {
  service_.unavailable_left = 100;
  absl::StatusOr<v1::GetFarmResponse> farm = client_->GetFarm();
  EXPECT_EQ(farm.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(std::string(farm.status().message()), HasSubstr("restarting"));
  EXPECT_EQ(service_.calls, 3);
}

TEST_F(GrpcOrchestratorTest, ARefusalIsTheAnswerAndNotTriedAgain) {
  absl::StatusOr<v1::Episode> episode = client_->GetEpisode("ep-9");
  EXPECT_EQ(episode.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(episode.status().message()), HasSubstr("ep-9"));
  EXPECT_EQ(service_.calls, 1);
}

}  // namespace
}  // namespace losae::fleet
