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
#include <optional>
#include <set>
#include <memory>
#include <string>

#include "absl/time/clock.h"
#include "common/search/look_plan.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "prometheus/registry.h"
#include "tests/orchestrator/fakes.h"
#include "tests/testing/error_details.h"
#include "tests/testing/loopback_server.h"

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
    losae::testing::LoopbackServer started = losae::testing::StartLoopbackServer(service_.get());
    server_ = std::move(started.server);
    ASSERT_NE(server_, nullptr);
    orchestrator_ = v1::SearchOrchestrator::NewStub(started.channel);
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

  // Searches `share` for the nails (which are nowhere) to the episode's end: the episode as
  // GetEpisode then gives it.
  v1::Episode SearchToTheEnd(const std::vector<std::string>& share) {
    v1::FindObjectRequest request = Find("nails");
    for (const std::string& w : share) request.add_waypoint_ids(w);
    grpc::ClientContext context;
    auto reader = orchestrator_->FindObject(&context, request);
    v1::EpisodeEvent first;
    EXPECT_TRUE(reader->Read(&first));
    const v1::EpisodeEvent last = LastEvent(*reader, first);
    EXPECT_EQ(last.state(), v1::EPISODE_STATE_NOT_FOUND) << last.message();
    grpc::ClientContext get_context;
    v1::GetEpisodeRequest get;
    get.set_episode_id(first.episode_id());
    v1::Episode episode;
    EXPECT_TRUE(orchestrator_->GetEpisode(&get_context, get, &episode).ok());
    return episode;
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
    // What a tablet offers "watch it" by, without reading the words.
    const std::optional<google::rpc::ErrorInfo> why =
        losae::testing::DetailOf<google::rpc::ErrorInfo>(find);
    ASSERT_TRUE(why.has_value());
    EXPECT_EQ(why->reason(), "EPISODE_RUNNING");
    EXPECT_EQ(why->domain(), "losae.v1");
    EXPECT_EQ(why->metadata().at("episode_id"), id);
    EXPECT_EQ(why->metadata().at("target_label"), "nails");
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

// Each refusal names what to fix or what was missing in the details a program reads: the field
// of a bad request, the episode id not found, the missing map.
TEST_F(OrchestratorServiceTest, RefusalsCarryTheDetailsAClientActsOn) {
  const auto field_of = [](const grpc::Status& status) {
    const std::optional<google::rpc::BadRequest> bad =
        losae::testing::DetailOf<google::rpc::BadRequest>(status);
    return bad.has_value() && bad->field_violations_size() == 1
               ? bad->field_violations(0).field()
               : std::string("(no single field violation)");
  };
  {
    grpc::ClientContext context;
    v1::Episode episode;
    const grpc::Status status =
        orchestrator_->GetEpisode(&context, v1::GetEpisodeRequest(), &episode);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(field_of(status), "episode_id");
  }
  {
    grpc::ClientContext context;
    v1::GetEpisodeRequest request;
    request.set_episode_id("ep-never");
    v1::Episode episode;
    const grpc::Status status = orchestrator_->GetEpisode(&context, request, &episode);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
    const std::optional<google::rpc::ResourceInfo> missing =
        losae::testing::DetailOf<google::rpc::ResourceInfo>(status);
    ASSERT_TRUE(missing.has_value());
    EXPECT_EQ(missing->resource_type(), "losae.v1.Episode");
    EXPECT_EQ(missing->resource_name(), "ep-never");
  }
  {
    v1::FindObjectRequest request = Find("nails");
    request.set_stop_mass(2);
    grpc::ClientContext context;
    auto reader = orchestrator_->FindObject(&context, request);
    v1::EpisodeEvent event;
    EXPECT_FALSE(reader->Read(&event));
    const grpc::Status status = reader->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(field_of(status), "stop_mass");
  }
  {
    grpc::ClientContext context;
    v1::ListEpisodesRequest request;
    request.set_page_token("not-a-token");
    v1::ListEpisodesResponse response;
    const grpc::Status status = orchestrator_->ListEpisodes(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(field_of(status), "page_token");
  }
  {
    grpc::ClientContext context;
    v1::ListEpisodesRequest request;
    request.set_target_label(std::string("nails\0", 6));
    v1::ListEpisodesResponse response;
    const grpc::Status status = orchestrator_->ListEpisodes(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(field_of(status), "target_label");
  }
  {
    grpc::ClientContext context;
    v1::GetFarmResponse farm;
    const grpc::Status status = orchestrator_->GetFarm(&context, v1::GetFarmRequest(), &farm);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    const std::optional<google::rpc::ErrorInfo> why =
        losae::testing::DetailOf<google::rpc::ErrorInfo>(status);
    EXPECT_EQ(why.has_value() ? why->reason() : "", "NO_MAP");
  }
}

// An exploration runs on its own: the client that started it goes away after its first event,
// the robot goes on; a watcher re-attaches from the sequence it had and gets the rest, numbered
// on, to DONE; a search meanwhile is refused naming the exploration. Another exploration is
// stopped by CancelExploration.
TEST_F(OrchestratorServiceTest, AnExplorationGoesOnWithoutItsClientAndIsWatchedAndCancelled) {
  v1::ExploreEvent first;
  {
    grpc::ClientContext context;
    auto reader = orchestrator_->Explore(&context, v1::ExploreRequest());
    ASSERT_TRUE(reader->Read(&first));
    context.TryCancel();  // the tablet's Wi-Fi drops
    (void)reader->Finish();
  }
  const std::string id = first.exploration_id();
  ASSERT_FALSE(id.empty());
  EXPECT_EQ(first.sequence(), 1);
  EXPECT_EQ(first.state(), v1::EXPLORATION_STATE_RUNNING);

  const grpc::Status find = AskToFind();
  if (!find.ok()) {  // (unless the exploration ended already)
    const std::optional<google::rpc::ErrorInfo> why =
        losae::testing::DetailOf<google::rpc::ErrorInfo>(find);
    ASSERT_TRUE(why.has_value()) << find.error_message();
    EXPECT_EQ(why->reason(), "EXPLORATION_RUNNING");
    EXPECT_EQ(why->metadata().at("exploration_id"), id);
  }

  grpc::ClientContext watch_context;
  v1::WatchExplorationRequest watch;
  watch.set_exploration_id(id);
  watch.set_from_sequence(first.sequence());
  auto watcher = orchestrator_->WatchExploration(&watch_context, watch);
  v1::ExploreEvent event;
  int64_t expected = first.sequence() + 1;
  v1::ExploreEvent last = first;
  while (watcher->Read(&event)) {
    EXPECT_EQ(event.sequence(), expected++) << "no event again, none left out";
    EXPECT_EQ(event.exploration_id(), id);
    last = event;
  }
  const grpc::Status watched = watcher->Finish();
  EXPECT_TRUE(watched.ok()) << watched.error_message();
  EXPECT_TRUE(last.done());
  EXPECT_EQ(last.state(), v1::EXPLORATION_STATE_DONE);
  EXPECT_GT(last.sequence(), 2) << "the robot went on to the other waypoints";

  {  // The whole record again, from the first, after it ended.
    grpc::ClientContext context;
    v1::WatchExplorationRequest again;
    again.set_exploration_id(id);
    auto replay = orchestrator_->WatchExploration(&context, again);
    int64_t replayed = 0;
    while (replay->Read(&event)) ++replayed;
    EXPECT_TRUE(replay->Finish().ok());
    EXPECT_EQ(replayed, last.sequence());
  }
  {  // Another id: NOT_FOUND, naming it.
    grpc::ClientContext context;
    v1::WatchExplorationRequest other;
    other.set_exploration_id("ex-never");
    auto none = orchestrator_->WatchExploration(&context, other);
    EXPECT_FALSE(none->Read(&event));
    const grpc::Status status = none->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
    const std::optional<google::rpc::ResourceInfo> missing =
        losae::testing::DetailOf<google::rpc::ResourceInfo>(status);
    ASSERT_TRUE(missing.has_value());
    EXPECT_EQ(missing->resource_type(), "losae.v1.Exploration");
    EXPECT_EQ(missing->resource_name(), "ex-never");
  }

  // A second exploration, cancelled: it ends CANCELLED, for its own stream too.
  grpc::ClientContext second_context;
  auto second = orchestrator_->Explore(&second_context, v1::ExploreRequest());
  ASSERT_TRUE(second->Read(&event));
  const std::string second_id = event.exploration_id();
  EXPECT_NE(second_id, id);
  grpc::ClientContext cancel_context;
  v1::CancelExplorationRequest cancel;
  cancel.set_exploration_id(second_id);
  v1::CancelExplorationResponse cancelled;
  ASSERT_TRUE(orchestrator_->CancelExploration(&cancel_context, cancel, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::EXPLORATION_STATE_CANCELLED);
  while (second->Read(&event)) last = event;
  EXPECT_EQ(last.state(), v1::EXPLORATION_STATE_CANCELLED);
  EXPECT_EQ(second->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The robot is free again.
  EXPECT_TRUE(AskToExplore().ok());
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

// A share of the map (FindObjectRequest.waypoint_ids, a fleet robot's part): only its waypoints
// are searched, and the episode ends NOT_FOUND once they all were; a share the map or the memory
// cannot serve is refused before the robot moves.
TEST_F(OrchestratorServiceTest, AShareIsSearchedAloneAndABadOneRefused) {
  const auto refusal = [&](const std::vector<std::string>& share,
                           v1::Coverage coverage = v1::COVERAGE_UNSPECIFIED) {
    v1::FindObjectRequest request = Find("nails");
    request.set_coverage(coverage);
    for (const std::string& w : share) request.add_waypoint_ids(w);
    grpc::ClientContext context;
    auto reader = orchestrator_->FindObject(&context, request);
    v1::EpisodeEvent event;
    EXPECT_FALSE(reader->Read(&event));
    return reader->Finish();
  };
  for (const std::vector<std::string>& bad :
       std::vector<std::vector<std::string>>{{"w1", "w1"}, {""}, {"w1", "w9"}}) {
    const grpc::Status status = refusal(bad);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
    const std::optional<google::rpc::BadRequest> field =
        losae::testing::DetailOf<google::rpc::BadRequest>(status);
    ASSERT_TRUE(field.has_value()) << status.error_message();
    EXPECT_EQ(field->field_violations(0).field(), "waypoint_ids");
  }
  EXPECT_THAT(refusal({"w1", "w9"}).error_message(), HasSubstr("\"w9\""));
  // w0 is the robot's start, where nothing is remembered: with only the remembered places to
  // cover there is nothing to search.
  const grpc::Status nothing_there = refusal({"w0"}, v1::COVERAGE_REMEMBERED_PLACES);
  EXPECT_EQ(nothing_there.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(losae::testing::DetailOf<google::rpc::ErrorInfo>(nothing_there)->reason(),
            "MEMORY_EMPTY");
  // Covering every waypoint, it is looked round and the episode ends NOT_FOUND.
  {
    const v1::Episode episode = SearchToTheEnd({"w0"});
    ASSERT_EQ(episode.stops_size(), 1);
    EXPECT_EQ(episode.stops(0).waypoint_id(), "w0");
    EXPECT_TRUE(episode.stops(0).looked_around());
    EXPECT_EQ(episode.end_reason(), v1::END_REASON_COVERAGE_COMPLETE);
  }

  const v1::Episode episode = SearchToTheEnd({"w2", "w3"});
  EXPECT_EQ(episode.end_reason(), v1::END_REASON_COVERAGE_COMPLETE);
  std::set<std::string> searched;
  for (const v1::StopResult& stop : episode.stops()) searched.insert(stop.waypoint_id());
  EXPECT_EQ(searched, (std::set<std::string>{"w2", "w3"}));
  EXPECT_EQ(episode.unsearched_waypoint_ids_size(), 0);
}

// A fleet asks where each robot stands before it splits a search: GetRobotStatus(connect) takes a
// robot no request has taken yet; without it the robot stays untaken.
TEST_F(OrchestratorServiceTest, RobotStatusTakesTheRobotOnlyWhenAskedTo) {
  v1::GetRobotStatusResponse untaken;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(orchestrator_->GetRobotStatus(&context, {}, &untaken).ok());
  }
  EXPECT_FALSE(untaken.connected());
  EXPECT_TRUE(untaken.waypoint_id().empty());
  v1::GetRobotStatusRequest connect;
  connect.set_connect(true);
  v1::GetRobotStatusResponse taken;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(orchestrator_->GetRobotStatus(&context, connect, &taken).ok());
  }
  EXPECT_TRUE(taken.connected()) << taken.error();
  EXPECT_TRUE(taken.motors_on());
  EXPECT_EQ(taken.waypoint_id(), "w0");
}

// A fleet prices each robot's part of a search as the robot will: GetRobotStatus says the time
// model the robot's next search prices with — the defaults for a robot with no work behind it,
// then what its episodes taught — and what a look round takes under it.
TEST_F(OrchestratorServiceTest, RobotStatusSaysHowTheRobotPricesItsWork) {
  const auto status = [&] {
    v1::GetRobotStatusResponse response;
    grpc::ClientContext context;
    EXPECT_TRUE(orchestrator_->GetRobotStatus(&context, {}, &response).ok());
    return response;
  };
  const search::LookGeometry looks;
  const v1::GetRobotStatusResponse before = status();
  EXPECT_EQ(before.time_model().walks(), 0);
  EXPECT_DOUBLE_EQ(before.time_model().walk_speed_mps(), search::TimeModel().walk_speed_mps);
  EXPECT_DOUBLE_EQ(before.look_around_seconds(),
                   search::LookAroundSeconds(search::TimeModel(), looks));

  SearchToTheEnd({"w2", "w3"});

  const v1::GetRobotStatusResponse after = status();
  EXPECT_GT(after.time_model().walks(), 0);
  EXPECT_GT(after.time_model().scans(), 0);
  // The fake robot walks a leg in half a second: far quicker than the default 1 m/s.
  EXPECT_GT(after.time_model().walk_speed_mps(), 2 * before.time_model().walk_speed_mps());
  search::TimeModel learned;
  learned.walk_speed_mps = after.time_model().walk_speed_mps();
  learned.scan_seconds_per_stop = after.time_model().scan_seconds_per_stop();
  learned.scan_seconds_per_object = after.time_model().scan_seconds_per_object();
  EXPECT_DOUBLE_EQ(after.look_around_seconds(), search::LookAroundSeconds(learned, looks));
}

}  // namespace
}  // namespace losae::orchestrator
