// losae.v1.FleetService on a real gRPC server on loopback, over fake orchestrators: the tablet's
// calls as the orchestrator answers them.
#include "services/fleet/service/fleet_service.h"

#include <unistd.h>

#include <cstdio>
#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/fleet/fleet_fakes.h"
#include "tests/testing/error_details.h"
#include "tests/testing/loopback_server.h"

namespace losae::fleet {
namespace {

using ::testing::HasSubstr;

// Resolves only the words it knows; the others get suggestions.
class PickyOrchestrator final : public RobotOrchestrator {
 public:
  explicit PickyOrchestrator(std::unique_ptr<fakes::FakeOrchestrator> inner) : inner_(std::move(inner)) {}
  absl::StatusOr<v1::ResolveTargetResponse> ResolveTarget(const std::string& text) override {
    v1::ResolveTargetResponse r;
    r.set_detector("aruco");
    if (text == "nails" || text == "a box of nails") {
      r.set_resolved_label("nails");
    } else {
      r.add_suggestions("nails");
    }
    return r;
  }
  absl::StatusOr<v1::GetFarmResponse> GetFarm() override { return inner_->GetFarm(); }
  absl::StatusOr<v1::GetRobotStatusResponse> RobotStatus(bool connect) override {
    return inner_->RobotStatus(connect);
  }
  absl::Status FindObject(const v1::FindObjectRequest& request,
                          const std::function<void(const v1::EpisodeEvent&)>& on_event,
                          StreamAbort* abort) override {
    return inner_->FindObject(request, on_event, abort);
  }
  absl::Status Explore(const v1::ExploreRequest& request,
                       const std::function<void(const v1::ExploreEvent&)>& on_event,
                       StreamAbort* abort) override {
    return inner_->Explore(request, on_event, abort);
  }
  absl::StatusOr<v1::Episode> GetEpisode(const std::string& id) override { return inner_->GetEpisode(id); }
  absl::Status CancelEpisode(const std::string& id) override { return inner_->CancelEpisode(id); }

 private:
  std::unique_ptr<fakes::FakeOrchestrator> inner_;
};

class FleetServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    farm_ = fakes::LineFarm(10, "a7");
    FleetDeps deps;
    deps.robots = {{"west", "10.0.0.21:50051"}, {"east", "10.0.0.22:50051"}};
    deps.orchestrators.push_back(std::make_unique<PickyOrchestrator>(
        std::make_unique<fakes::FakeOrchestrator>(&farm_, "a0", 50)));
    deps.orchestrators.push_back(std::make_unique<PickyOrchestrator>(
        std::make_unique<fakes::FakeOrchestrator>(&farm_, "a9", 50)));
    deps.reasoning = std::make_unique<fakes::EvenReasoning>();
    const std::string path =
        ::testing::TempDir() + "/fleet-service-" + std::to_string(getpid()) + ".db";
    std::remove(path.c_str());
    absl::StatusOr<std::unique_ptr<orchestrator::EpisodeStore>> store =
        orchestrator::EpisodeStore::Open(path, "fleet");
    ASSERT_TRUE(store.ok()) << store.status();
    deps.store = *std::move(store);
    service_ = std::make_unique<FleetServiceImpl>(std::move(deps), FleetSearchConfig());
    losae::testing::LoopbackServer started = losae::testing::StartLoopbackServer(service_.get());
    server_ = std::move(started.server);
    ASSERT_NE(server_, nullptr);
    fleet_ = v1::FleetService::NewStub(started.channel);
  }
  void TearDown() override {
    if (server_ != nullptr)
      server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
    service_.reset();
  }
  // FindObject to its end: the events, and the stream's status.
  grpc::Status Find(const std::string& target, std::vector<v1::EpisodeEvent>* events) {
    grpc::ClientContext context;
    v1::FindObjectRequest request;
    request.set_target_label(target);
    auto reader = fleet_->FindObject(&context, request);
    v1::EpisodeEvent event;
    while (reader->Read(&event)) events->push_back(event);
    return reader->Finish();
  }

  fakes::Farm farm_;
  std::unique_ptr<FleetServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::FleetService::Stub> fleet_;
};

TEST_F(FleetServiceTest, AFleetSearchStreamsAndIsKept) {
  std::vector<v1::EpisodeEvent> events;
  ASSERT_TRUE(Find("a box of nails", &events).ok());
  ASSERT_FALSE(events.empty());
  const v1::EpisodeEvent& last = events.back();
  EXPECT_EQ(last.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_TRUE(last.robot().empty());
  const std::string id = last.episode_id();
  EXPECT_THAT(id, ::testing::StartsWith("fl-"));
  for (size_t i = 0; i < events.size(); ++i) EXPECT_EQ(events[i].sequence(), static_cast<int64_t>(i + 1));

  grpc::ClientContext get_context;
  v1::GetEpisodeRequest get;
  get.set_episode_id(id);
  v1::Episode episode;
  ASSERT_TRUE(fleet_->GetEpisode(&get_context, get, &episode).ok());
  EXPECT_EQ(episode.robot(), "east");
  EXPECT_EQ(episode.asked_target(), "a box of nails");
  EXPECT_EQ(episode.request().target_label(), "nails");
  EXPECT_EQ(episode.parts_size(), 2);

  // Re-attached after the fifth event: the rest only.
  grpc::ClientContext watch_context;
  v1::WatchEpisodeRequest watch;
  watch.set_episode_id(id);
  watch.set_from_sequence(5);
  auto reader = fleet_->WatchEpisode(&watch_context, watch);
  v1::EpisodeEvent event;
  std::vector<int64_t> sequences;
  while (reader->Read(&event)) sequences.push_back(event.sequence());
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_FALSE(sequences.empty());
  EXPECT_EQ(sequences.front(), 6);
  EXPECT_EQ(sequences.size(), events.size() - 5);

  grpc::ClientContext list_context;
  v1::ListEpisodesRequest list;
  v1::ListEpisodesResponse listed;
  ASSERT_TRUE(fleet_->ListEpisodes(&list_context, list, &listed).ok());
  ASSERT_EQ(listed.episodes_size(), 1);
  EXPECT_EQ(listed.episodes(0).id(), id);

  grpc::ClientContext robots_context;
  v1::ListRobotsResponse robots;
  ASSERT_TRUE(fleet_->ListRobots(&robots_context, {}, &robots).ok());
  ASSERT_EQ(robots.robots_size(), 2);
  EXPECT_EQ(robots.robots(0).name(), "west");
  EXPECT_TRUE(robots.robots(1).reachable());
}

TEST_F(FleetServiceTest, BadRequestsAreNamed) {
  std::vector<v1::EpisodeEvent> events;
  grpc::Status status = Find("", &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  status = Find("spanner", &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("\"spanner\""));
  EXPECT_EQ(losae::testing::DetailOf<google::rpc::ErrorInfo>(status)->reason(), "UNKNOWN_TARGET");
  EXPECT_TRUE(events.empty());
  grpc::ClientContext get_context;
  v1::GetEpisodeRequest get;
  get.set_episode_id("fl-none");
  v1::Episode episode;
  status = fleet_->GetEpisode(&get_context, get, &episode);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  grpc::ClientContext watch_context;
  v1::WatchEpisodeRequest watch;
  watch.set_episode_id("fl-none");
  watch.set_from_sequence(-1);
  auto reader = fleet_->WatchEpisode(&watch_context, watch);
  v1::EpisodeEvent event;
  EXPECT_FALSE(reader->Read(&event));
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  grpc::ClientContext explore_context;
  v1::ExploreRequest explore;
  explore.add_waypoint_ids("zz");
  auto explorer = fleet_->Explore(&explore_context, explore);
  v1::ExploreEvent explored;
  while (explorer->Read(&explored)) {
  }
  status = explorer->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(losae::testing::DetailOf<google::rpc::BadRequest>(status)->field_violations(0).field(),
            "waypoint_ids");
}

TEST_F(FleetServiceTest, OneFleetSearchAtATimeAndCancel) {
  farm_.target_waypoint = "";  // a search that runs to full coverage: 50 ms a stop
  grpc::ClientContext context;
  v1::FindObjectRequest request;
  request.set_target_label("nails");
  auto reader = fleet_->FindObject(&context, request);
  v1::EpisodeEvent first;
  ASSERT_TRUE(reader->Read(&first));
  std::vector<v1::EpisodeEvent> refused;
  const grpc::Status busy = Find("nails", &refused);
  EXPECT_EQ(busy.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(losae::testing::DetailOf<google::rpc::ErrorInfo>(busy)->reason(), "EPISODE_RUNNING");
  grpc::ClientContext cancel_context;
  v1::CancelEpisodeRequest cancel;
  cancel.set_episode_id(first.episode_id());
  v1::CancelEpisodeResponse cancelled;
  ASSERT_TRUE(fleet_->CancelEpisode(&cancel_context, cancel, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::EPISODE_STATE_CANCELLED);
  v1::EpisodeEvent event;
  v1::EpisodeEvent last = first;
  while (reader->Read(&event)) last = event;
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(last.state(), v1::EPISODE_STATE_CANCELLED);
}

}  // namespace
}  // namespace losae::fleet
