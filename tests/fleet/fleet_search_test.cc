// FleetSearch against orchestrators that behave as real ones do on their side of the wire: an
// episode per FindObject over its share, events as it goes, cancel, a stream broken when the
// process dies.
#include "services/fleet/core/fleet_search.h"
#include "services/fleet/core/fleet_explore.h"

#include <atomic>
#include <chrono>
#include <set>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::fleet {
namespace {

using ::testing::HasSubstr;

// The farm: a line a0 … a9, 10 m apart, one remembered object at each waypoint.
struct Farm {
  v1::GetFarmResponse farm;
  std::string target_waypoint;  // empty: the target is nowhere
};

Farm LineFarm(int n, const std::string& target_at) {
  Farm f;
  f.target_waypoint = target_at;
  for (int i = 0; i < n; ++i) {
    v1::Waypoint* w = f.farm.mutable_map()->add_waypoints();
    w->set_id("a" + std::to_string(i));
    w->set_x(10.0 * i);
    if (i > 0) {
      v1::Edge* e = f.farm.mutable_map()->add_edges();
      e->set_from("a" + std::to_string(i - 1));
      e->set_to("a" + std::to_string(i));
    }
    v1::SeenObject* o = f.farm.add_objects();
    o->set_label(i % 2 ? "bucket" : "crate");
    o->set_waypoint_id(w->id());
    o->set_state(v1::OBJECT_STATE_PRESENT);
  }
  return f;
}

class FakeOrchestrator final : public RobotOrchestrator {
 public:
  FakeOrchestrator(const Farm* farm, std::string start, int stop_ms)
      : farm_(farm), at_(std::move(start)), stop_ms_(stop_ms) {}

  // The process dies after this many stops of its next episode (its stream breaks).
  std::atomic<int> die_after_stops{-1};
  std::atomic<bool> dead{false};
  std::atomic<int> episodes{0};

  absl::StatusOr<v1::ResolveTargetResponse> ResolveTarget(const std::string& text) override {
    if (dead) return absl::UnavailableError("connection refused");
    v1::ResolveTargetResponse r;
    r.set_resolved_label(text);
    return r;
  }
  absl::StatusOr<v1::GetFarmResponse> GetFarm() override {
    if (dead) return absl::UnavailableError("connection refused");
    return farm_->farm;
  }
  absl::StatusOr<v1::GetRobotStatusResponse> RobotStatus(bool connect) override {
    if (dead) return absl::UnavailableError("connection refused");
    std::lock_guard<std::mutex> lock(mu_);
    v1::GetRobotStatusResponse s;
    s.set_connected(true);
    s.set_motors_on(true);
    s.set_localized(true);
    s.set_waypoint_id(at_);
    s.mutable_estop()->set_stop_level("NONE");
    return s;
  }
  absl::Status FindObject(const v1::FindObjectRequest& request,
                          const std::function<void(const v1::EpisodeEvent&)>& on_event,
                          StreamAbort* abort) override {
    if (dead) return absl::UnavailableError("connection refused");
    std::atomic<bool> aborted{false};
    abort->Set([&aborted] { aborted = true; });
    v1::Episode episode;
    {
      std::lock_guard<std::mutex> lock(mu_);
      episode.set_id(absl::StrCat("ep-", ++episodes));
      *episode.mutable_request() = request;
      current_ = episode.id();
      cancel_ = false;
    }
    const auto emit = [&](v1::EpisodeState state, const v1::StopResult* stop) {
      v1::EpisodeEvent e;
      e.set_episode_id(episode.id());
      e.set_state(state);
      e.set_distance_walked(episode.distance_walked());
      if (stop != nullptr) *e.mutable_stop() = *stop;
      on_event(e);
    };
    emit(v1::EPISODE_STATE_REASONING, nullptr);
    int stops = 0;
    v1::EpisodeState end = v1::EPISODE_STATE_NOT_FOUND;
    for (const std::string& w : request.waypoint_ids()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(stop_ms_));
      if (aborted) {
        abort->Clear();
        return absl::CancelledError("stream cancelled");
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (cancel_) {
          end = v1::EPISODE_STATE_CANCELLED;
          break;
        }
        at_ = w;
      }
      if (die_after_stops >= 0 && stops >= die_after_stops) {
        dead = true;
        abort->Clear();
        return absl::UnavailableError("Socket closed");
      }
      v1::StopResult stop;
      stop.set_waypoint_id(w);
      stop.set_found(w == farm_->target_waypoint);
      episode.set_distance_walked(episode.distance_walked() + 10);
      *episode.add_stops() = stop;
      ++stops;
      emit(v1::EPISODE_STATE_SCANNING, &stop);
      if (stop.found()) {
        emit(v1::EPISODE_STATE_APPROACHING, nullptr);
        episode.set_found(true);
        episode.set_found_waypoint_id(w);
        end = v1::EPISODE_STATE_SUCCEEDED;
        break;
      }
    }
    episode.set_state(end);
    {
      std::lock_guard<std::mutex> lock(mu_);
      records_[episode.id()] = episode;
    }
    emit(end, nullptr);
    abort->Clear();
    return absl::OkStatus();
  }
  // Sweeps its share's waypoints in order, an event each, then DONE; dies as FindObject does.
  absl::Status Explore(const v1::ExploreRequest& request,
                       const std::function<void(const v1::ExploreEvent&)>& on_event,
                       StreamAbort*) override {
    if (dead) return absl::UnavailableError("connection refused");
    int swept = 0;
    double walked = 0;
    for (const std::string& w : request.waypoint_ids()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(stop_ms_));
      if (die_after_stops >= 0 && swept >= die_after_stops) {
        dead = true;
        return absl::UnavailableError("Socket closed");
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        at_ = w;
        swept_.push_back(w);
      }
      walked += 10;
      v1::ExploreEvent e;
      e.set_state(v1::EXPLORATION_STATE_RUNNING);
      e.set_waypoint_id(w);
      e.set_waypoint_index(++swept);
      e.set_distance_walked(walked);
      on_event(e);
    }
    v1::ExploreEvent done;
    done.set_state(v1::EXPLORATION_STATE_DONE);
    done.set_done(true);
    done.set_distance_walked(walked);
    on_event(done);
    return absl::OkStatus();
  }
  std::vector<std::string> Swept() {
    std::lock_guard<std::mutex> lock(mu_);
    return swept_;
  }
  absl::StatusOr<v1::Episode> GetEpisode(const std::string& id) override {
    if (dead) return absl::UnavailableError("connection refused");
    std::lock_guard<std::mutex> lock(mu_);
    auto it = records_.find(id);
    if (it == records_.end()) return absl::NotFoundError(id);
    return it->second;
  }
  absl::Status CancelEpisode(const std::string& id) override {
    if (dead) return absl::UnavailableError("connection refused");
    std::lock_guard<std::mutex> lock(mu_);
    if (id == current_) cancel_ = true;
    return absl::OkStatus();
  }

 private:
  const Farm* farm_;
  std::mutex mu_;
  std::string at_;
  const int stop_ms_;
  std::string current_;
  bool cancel_ = false;
  std::map<std::string, v1::Episode> records_;
  std::vector<std::string> swept_;
};

// Every remembered kind alike.
class EvenReasoning final : public orchestrator::ReasoningClient {
 public:
  absl::StatusOr<v1::ScoreObjectsResponse> ScoreObjects(const v1::ScoreObjectsRequest& r) override {
    v1::ScoreObjectsResponse out;
    for (const std::string& l : r.seen_labels()) {
      v1::ScoredObject* s = out.add_scores();
      s->set_label(l);
      s->set_probability(1.0 / r.seen_labels_size());
    }
    return out;
  }
  absl::StatusOr<v1::ScoreRoomsResponse> ScoreRooms(const v1::ScoreRoomsRequest&) override {
    return absl::UnimplementedError("");
  }
  absl::StatusOr<v1::SimilarityResponse> Similarity(const v1::SimilarityRequest&) override {
    return absl::UnimplementedError("");
  }
  absl::StatusOr<v1::ResolveLabelResponse> ResolveLabel(const v1::ResolveLabelRequest&) override {
    return absl::UnimplementedError("");
  }
};

class FleetSearchTest : public ::testing::Test {
 protected:
  void SetUp() override { farm_ = LineFarm(10, "a7"); }
  void AddRobot(const std::string& name, const std::string& start, int stop_ms = 5) {
    robots_.push_back(std::make_unique<FakeOrchestrator>(&farm_, start, stop_ms));
    members_.push_back({name, "127.0.0.1:0", robots_.back().get()});
  }
  v1::Episode Run(FleetSearch* search = nullptr) {
    v1::Episode episode;
    episode.set_id("fl-1");
    episode.mutable_request()->set_target_label("nails");
    if (search != nullptr) return search->Run(episode);
    FleetSearch own(members_, &reasoning_, FleetSearchConfig(), nullptr);
    return own.Run(episode);
  }
  static std::set<std::string> Searched(const v1::Episode& e) {
    std::set<std::string> out;
    for (const v1::StopResult& s : e.stops()) out.insert(s.waypoint_id());
    return out;
  }

  Farm farm_;
  EvenReasoning reasoning_;
  std::vector<std::unique_ptr<FakeOrchestrator>> robots_;
  std::vector<FleetMember> members_;
};

TEST_F(FleetSearchTest, TheRobotNearTheTargetFindsItAndTheOtherIsCancelled) {
  AddRobot("west", "a0");
  AddRobot("east", "a9");
  const v1::Episode e = Run();
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.failure_reason();
  EXPECT_EQ(e.end_reason(), v1::END_REASON_FOUND);
  EXPECT_EQ(e.robot(), "east");
  EXPECT_EQ(e.found_waypoint_id(), "a7");
  ASSERT_EQ(e.parts_size(), 2);
  EXPECT_EQ(e.parts(0).robot(), "west");
  EXPECT_EQ(e.parts(0).state(), v1::EPISODE_STATE_CANCELLED);
  EXPECT_EQ(e.parts(1).state(), v1::EPISODE_STATE_SUCCEEDED);
  // The two shares are the map, once.
  std::set<std::string> shared;
  for (const v1::EpisodePart& p : e.parts()) {
    for (const std::string& w : p.waypoint_ids()) EXPECT_TRUE(shared.insert(w).second) << w;
  }
  EXPECT_EQ(shared.size(), 10u);
  // The robots' events come on the fleet's stream, tagged and numbered in its own sequence.
  std::set<std::string> tagged;
  for (int i = 0; i < e.events_size(); ++i) {
    EXPECT_EQ(e.events(i).sequence(), i + 1);
    EXPECT_EQ(e.events(i).episode_id(), "fl-1");
    tagged.insert(e.events(i).robot());
  }
  EXPECT_EQ(tagged, (std::set<std::string>{"", "west", "east"}));
}

TEST_F(FleetSearchTest, ARobotThatDropsOutHasWhatItLeftSearchedByTheOther) {
  farm_.target_waypoint = "a3";  // in the west robot's share
  AddRobot("west", "a0", 20);
  AddRobot("east", "a9", 20);
  robots_[0]->die_after_stops = 1;
  const v1::Episode e = Run();
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.failure_reason();
  EXPECT_EQ(e.robot(), "east");
  EXPECT_EQ(e.found_waypoint_id(), "a3");
  ASSERT_GE(e.parts_size(), 3);
  EXPECT_THAT(e.parts(0).failure_reason(), HasSubstr("Socket closed"));
  EXPECT_EQ(e.parts(e.parts_size() - 1).round(), 2);
  EXPECT_EQ(e.parts(e.parts_size() - 1).robot(), "east");
}

TEST_F(FleetSearchTest, NotFoundOnlyOnceEveryPlaceWasSearched) {
  farm_.target_waypoint = "";
  AddRobot("west", "a0");
  AddRobot("east", "a9");
  const v1::Episode e = Run();
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_EQ(e.end_reason(), v1::END_REASON_COVERAGE_COMPLETE);
  EXPECT_EQ(Searched(e).size(), 10u);
  EXPECT_EQ(e.unsearched_waypoint_ids_size(), 0);
  EXPECT_FALSE(e.found());
}

// One robot much quicker than the other: once it is done with its share, what the slow one has
// left is split again between them.
TEST_F(FleetSearchTest, ARobotDoneEarlyTakesOverPartOfTheOthersShare) {
  farm_.target_waypoint = "a5";
  AddRobot("quick", "a0", 1);
  AddRobot("slow", "a9", 60);
  const v1::Episode e = Run();
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.failure_reason();
  bool second_round = false;
  for (const v1::EpisodePart& p : e.parts()) second_round = second_round || p.round() == 2;
  EXPECT_TRUE(second_round);
  EXPECT_EQ(e.robot(), "quick");
}

TEST_F(FleetSearchTest, NoRobotAnsweringFailsNamingEach) {
  AddRobot("west", "a0");
  AddRobot("east", "a9");
  robots_[0]->dead = true;
  robots_[1]->dead = true;
  const v1::Episode e = Run();
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_THAT(e.failure_reason(), HasSubstr("west: connection refused"));
  EXPECT_THAT(e.failure_reason(), HasSubstr("east: connection refused"));
}

TEST_F(FleetSearchTest, CancelStopsEveryPart) {
  farm_.target_waypoint = "";
  AddRobot("west", "a0", 100);
  AddRobot("east", "a9", 100);
  FleetSearch search(members_, &reasoning_, FleetSearchConfig(), nullptr);
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    search.Cancel();
  });
  const v1::Episode e = Run(&search);
  canceller.join();
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_CANCELLED);
  EXPECT_EQ(e.end_reason(), v1::END_REASON_CANCELLED);
  for (const v1::EpisodePart& p : e.parts()) EXPECT_EQ(p.state(), v1::EPISODE_STATE_CANCELLED);
  EXPECT_LT(Searched(e).size(), 10u);
}

// An exploration split between two robots sweeps every waypoint once, each robot its own end of
// the line; one that dies mid-way has the rest of its share swept by the other.
TEST_F(FleetSearchTest, AnExplorationIsSplitAndWhatAFailedRobotLeftIsSweptByTheOther) {
  AddRobot("west", "a0");
  AddRobot("east", "a9");
  std::vector<v1::ExploreEvent> events;
  ASSERT_TRUE(ExploreWithFleet(members_, {}, search::TimeModel(),
                               [&](const v1::ExploreEvent& e) { events.push_back(e); })
                  .ok());
  std::vector<std::string> west = robots_[0]->Swept(), east = robots_[1]->Swept();
  EXPECT_EQ(west.front(), "a0");
  EXPECT_EQ(east.front(), "a9");
  std::multiset<std::string> all(west.begin(), west.end());
  all.insert(east.begin(), east.end());
  EXPECT_EQ(all.size(), 10u);
  EXPECT_EQ(std::set<std::string>(all.begin(), all.end()).size(), 10u);
  ASSERT_FALSE(events.empty());
  EXPECT_TRUE(events.back().done());
  EXPECT_TRUE(events.back().robot().empty());
  EXPECT_DOUBLE_EQ(events.back().distance_walked(), 100);

  robots_.clear();
  members_.clear();
  AddRobot("west", "a0");
  AddRobot("east", "a9");
  robots_[1]->die_after_stops = 2;
  ASSERT_TRUE(ExploreWithFleet(members_, {}, search::TimeModel(), [](const v1::ExploreEvent&) {}).ok());
  west = robots_[0]->Swept();
  east = robots_[1]->Swept();
  EXPECT_EQ(east.size(), 2u);
  std::set<std::string> covered(west.begin(), west.end());
  covered.insert(east.begin(), east.end());
  EXPECT_EQ(covered.size(), 10u);
  // No orchestrator answering: UNAVAILABLE.
  robots_[0]->dead = true;
  const absl::Status none =
      ExploreWithFleet(members_, {}, search::TimeModel(), [](const v1::ExploreEvent&) {});
  EXPECT_EQ(none.code(), absl::StatusCode::kUnavailable) << none;
  v1::ExploreRequest unknown;
  unknown.add_waypoint_ids("zz");
  robots_[0]->dead = false;
  EXPECT_EQ(ExploreWithFleet(members_, unknown, search::TimeModel(), [](const v1::ExploreEvent&) {}).code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace losae::fleet
