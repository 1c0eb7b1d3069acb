// The orchestrator's service over real gRPC on loopback, against fakes of the robot and of the
// services it calls (the object memory and the episode store are the real SQLite ones): one search
// at a time, a refusal that names the running episode whole while that episode moves on, and
// cancellation. Run under ThreadSanitizer too (tools/test.sh): the episode's thread rewrites what
// the refusals read.
#include "services/orchestrator/service/orchestrator_service.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "prometheus/registry.h"
#include "tests/orchestrator/fakes.h"

namespace losae::orchestrator {
namespace {

using ::testing::HasSubstr;

class OrchestratorServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path =
        ::testing::TempDir() + "/orchestrator-service-" + std::to_string(getpid()) + ".db";
    std::remove(path.c_str());
    absl::StatusOr<std::unique_ptr<ObjectMemory>> memory = ObjectMemory::Open(path);
    absl::StatusOr<std::unique_ptr<EpisodeStore>> store = EpisodeStore::Open(path);
    absl::StatusOr<std::unique_ptr<LearnedStore>> learned = LearnedStore::Open(path);
    ASSERT_TRUE(learned.ok()) << learned.status();
    ASSERT_TRUE(memory.ok()) << memory.status();
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE(fakes::RememberTheLine(**memory).ok());
    auto reasoning = std::make_unique<fakes::FakeReasoning>();
    reasoning->scores = {{"hammer", 0.6}, {"bucket", 0.3}, {"hose", 0.1}};
    auto perception = std::make_unique<fakes::FakePerception>();
    perception->labels = {"nails", "hammer", "bucket", "hose"};  // the nails are nowhere
    OrchestratorDeps deps{[] {
                            auto robot = std::make_unique<fakes::FakeRobot>();
                            // 0.5 s a leg (about 5 s an episode): long enough to be asked
                            // about many times, even under ThreadSanitizer on a loaded machine.
                            robot->step_time = absl::Milliseconds(50);
                            return robot;
                          },
                          std::move(reasoning),
                          std::make_unique<fakes::FakePlanning>(),
                          std::move(perception),
                          *std::move(memory),
                          *std::move(store),
                          nullptr,
                          *std::move(learned)};
    service_ = std::make_unique<OrchestratorServiceImpl>(std::move(deps), OrchestratorConfig{},
                                                         registry_);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port, 0);
    orchestrator_ = v1::SearchOrchestrator::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  }

  void TearDown() override {
    if (server_ != nullptr)
      server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
    service_.reset();  // cancels a running episode and waits for it
  }

  static v1::FindObjectRequest Find(const std::string& target) {
    v1::FindObjectRequest request;
    request.set_target_label(target);
    return request;
  }

  // OK when the service lets the call in (its first event came; the call is then dropped, as a
  // tablet that goes away), else the refusal, which ends the call before any event.
  grpc::Status AskToFind() {
    grpc::ClientContext context;
    auto reader = orchestrator_->FindObject(&context, Find("nails"));
    v1::EpisodeEvent event;
    if (reader->Read(&event)) return grpc::Status::OK;
    return reader->Finish();
  }

  grpc::Status AskToExplore() {
    grpc::ClientContext context;
    auto reader = orchestrator_->Explore(&context, v1::ExploreRequest());
    v1::ExploreEvent event;
    if (reader->Read(&event)) return grpc::Status::OK;
    return reader->Finish();
  }

  // Reads a stream to its end: the last event.
  static v1::EpisodeEvent LastEvent(grpc::ClientReader<v1::EpisodeEvent>& reader,
                                    v1::EpisodeEvent last) {
    v1::EpisodeEvent event;
    while (reader.Read(&event)) last = event;
    EXPECT_TRUE(reader.Finish().ok());
    return last;
  }

  prometheus::Registry registry_;
  std::unique_ptr<OrchestratorServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::SearchOrchestrator::Stub> orchestrator_;
};

TEST_F(OrchestratorServiceTest, WhileASearchRunsEveryOtherIsRefusedNamingItWhole) {
  grpc::ClientContext context;
  auto first = orchestrator_->FindObject(&context, Find("nails"));
  v1::EpisodeEvent started;
  ASSERT_TRUE(first->Read(&started));
  const std::string id = started.episode_id();
  ASSERT_FALSE(id.empty());
  // Asked again and again while the episode walks, scans and publishes each step, until it is
  // over and a new search or an exploration is let in (the episode may end between two asks).
  int refusals = 0;
  bool let_in = false;
  for (int attempt = 0; attempt < 2000; ++attempt) {
    const grpc::Status find = AskToFind();
    let_in = find.ok();
    if (let_in) break;
    ++refusals;
    EXPECT_EQ(find.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_THAT(find.error_message(),
                HasSubstr("episode " + id + " is running on this robot (nails)"));
    const grpc::Status explore = AskToExplore();
    let_in = explore.ok();
    if (let_in) break;
    EXPECT_EQ(explore.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_THAT(explore.error_message(), HasSubstr("episode " + id + " is running"));
    absl::SleepFor(absl::Milliseconds(5));
  }
  EXPECT_TRUE(let_in) << "still refused after 2000 tries";
  // Legs of 0.5 s each: asked several times before the search was over.
  EXPECT_GE(refusals, 5);
  const v1::EpisodeEvent last = LastEvent(*first, started);
  EXPECT_EQ(last.episode_id(), id);
  EXPECT_EQ(last.state(), v1::EPISODE_STATE_NOT_FOUND);
}

TEST_F(OrchestratorServiceTest, ACancelledSearchEndsCancelledAndLetsTheNextOneIn) {
  grpc::ClientContext context;
  auto first = orchestrator_->FindObject(&context, Find("nails"));
  v1::EpisodeEvent started;
  ASSERT_TRUE(first->Read(&started));
  grpc::ClientContext cancel_context;
  v1::CancelEpisodeRequest cancel;
  cancel.set_episode_id(started.episode_id());
  v1::CancelEpisodeResponse cancelled;
  ASSERT_TRUE(orchestrator_->CancelEpisode(&cancel_context, cancel, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::EPISODE_STATE_CANCELLED);
  EXPECT_EQ(LastEvent(*first, started).state(), v1::EPISODE_STATE_CANCELLED);
  // Over: the next search runs, as a new episode.
  grpc::ClientContext next_context;
  auto next = orchestrator_->FindObject(&next_context, Find("nails"));
  v1::EpisodeEvent next_started;
  ASSERT_TRUE(next->Read(&next_started));
  EXPECT_NE(next_started.episode_id(), started.episode_id());
  grpc::ClientContext cancel_next_context;
  cancel.set_episode_id(next_started.episode_id());
  ASSERT_TRUE(orchestrator_->CancelEpisode(&cancel_next_context, cancel, &cancelled).ok());
  EXPECT_EQ(LastEvent(*next, next_started).state(), v1::EPISODE_STATE_CANCELLED);
  // The state gauge shows one state: idle, not CANCELLED beside IDLE.
  std::map<std::string, double> states;
  for (const prometheus::MetricFamily& family : registry_.Collect()) {
    if (family.name != "losae_episode_state") continue;
    for (const prometheus::ClientMetric& metric : family.metric)
      states[metric.label.at(0).value] = metric.gauge.value;
  }
  double total = 0;
  for (const auto& [state, value] : states) total += value;
  EXPECT_EQ(total, 1.0);
  EXPECT_EQ(states["IDLE"], 1.0);
  EXPECT_EQ(states["EPISODE_STATE_CANCELLED"], 0.0);
}

}  // namespace
}  // namespace losae::orchestrator
