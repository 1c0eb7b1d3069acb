// FleetSearch against orchestrators that behave as real ones do on their side of the wire: an
// episode per FindObject over its share, events as it goes, cancel, a stream broken when the
// process dies.
#include "services/fleet/core/fleet_search.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/fleet/core/fleet_explore.h"
#include "tests/fleet/fleet_fakes.h"

namespace losae::fleet {
namespace {

using ::testing::HasSubstr;

using fakes::EvenReasoning;
using fakes::FakeOrchestrator;
using fakes::Farm;
using fakes::LineFarm;

// What an orchestrator's GetRobotStatus says of the robot's time model: `walks` and `scans` the
// work it was learned from (0: the defaults).
v1::TimeModel Pace(double walk_speed_mps, double per_stop, double per_object, int walks,
                   int scans = 0) {
  v1::TimeModel model;
  model.set_walk_speed_mps(walk_speed_mps);
  model.set_scan_seconds_per_stop(per_stop);
  model.set_scan_seconds_per_object(per_object);
  model.set_find_seconds(30);
  model.set_walks(walks);
  model.set_scans(scans);
  return model;
}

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
  // Found by `robot` at `waypoint`.
  static void ExpectFoundBy(const v1::Episode& e, const std::string& robot,
                            const std::string& waypoint) {
    EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.failure_reason();
    EXPECT_EQ(e.robot(), robot);
    EXPECT_EQ(e.found_waypoint_id(), waypoint);
  }
  // Found by `robot` at `waypoint` in a second split of the search (the first round's parts
  // ended without the find).
  static void ExpectFoundInTheSecondRound(const v1::Episode& e, const std::string& robot,
                                          const std::string& waypoint) {
    ExpectFoundBy(e, robot, waypoint);
    ASSERT_GE(e.parts_size(), 3);
    EXPECT_EQ(e.parts(e.parts_size() - 1).round(), 2);
  }
  // The farm's memory without the objects at `waypoints`.
  void NothingRememberedAt(const std::set<std::string>& waypoints) {
    auto* objects = farm_.farm.mutable_objects();
    for (int i = objects->size() - 1; i >= 0; --i) {
      if (waypoints.count(objects->Get(i).waypoint_id())) objects->DeleteSubrange(i, 1);
    }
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

// The split prices each robot at the pace its orchestrator reports (learned from the robot's own
// work): the one that walks and scans at a third of the other's speed gets the smaller share.
TEST_F(FleetSearchTest, EachRobotIsPricedAtThePaceItReports) {
  farm_.target_waypoint = "a0";  // west's first stop, long before east is done
  AddRobot("west", "a0");
  AddRobot("east", "a9", 200);
  robots_[0]->ReportPace(Pace(1, 4, 6, /*walks=*/12), 17.5);
  robots_[1]->ReportPace(Pace(1.0 / 3, 12, 18, /*walks=*/12, /*scans=*/9), 52.5);
  const v1::Episode e = Run();
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.failure_reason();
  ASSERT_EQ(e.parts_size(), 2);
  EXPECT_EQ(e.parts(1).robot(), "east");
  EXPECT_GE(e.parts(0).waypoint_ids_size(), 7);
  EXPECT_LE(e.parts(1).waypoint_ids_size(), 3);
  // A pace the split cannot price with is taken for none: the other's prices both.
  robots_[1]->ReportPace(v1::TimeModel(), 0);
  const v1::Episode alike = Run();
  ASSERT_EQ(alike.parts_size(), 2);
  EXPECT_EQ(alike.parts(1).waypoint_ids_size(), 5);
}

// A robot with no work behind it (its orchestrator's defaults) is priced as the robots that have
// some go, not at the defaults: here (a simulator at twenty times real speed) those would make
// it look twenty times slower than its twin and leave it almost nothing.
TEST_F(FleetSearchTest, ANewRobotIsPricedAsItsPeersGo) {
  // West finds the target at its first stop, long before east is done with its share (which
  // would split the search again and cancel west).
  farm_.target_waypoint = "a0";
  AddRobot("west", "a0");
  AddRobot("east", "a9", 200);
  robots_[0]->ReportPace(Pace(20, 0.25, 1.05, /*walks=*/40, /*scans=*/30), 2.6);
  v1::TimeModel defaults = Pace(1, 4, 6, /*walks=*/0);
  robots_[1]->ReportPace(defaults, 17.5);
  const v1::Episode e = Run();
  ASSERT_EQ(e.parts_size(), 2);
  EXPECT_EQ(e.parts(1).robot(), "east");
  EXPECT_EQ(e.parts(1).waypoint_ids_size(), 5);
  // Once it has worked, its own pace prices it.
  defaults.set_walks(3);
  robots_[1]->ReportPace(defaults, 17.5);
  const v1::Episode own = Run();
  ASSERT_GE(own.parts_size(), 1);
  EXPECT_EQ(own.parts(0).robot(), "west");
  EXPECT_GE(own.parts(0).waypoint_ids_size(), 9);  // east at most one of the ten
}

// The fleet's cancel (a split again) crosses a find: the robot, walking to the target's place
// when it was called away, ends that stop, sees the target, then stops. It is sent back to the
// target, and the search ends found, not CANCELLED with the target seen.
TEST_F(FleetSearchTest, ARobotCalledAwayAsItSeesTheTargetIsSentBackToIt) {
  farm_.target_waypoint = "a0";  // the west robot's first stop, walked to slowly
  AddRobot("west", "a0", 500);
  AddRobot("east", "a9", 5);
  robots_[0]->ends_its_stop_before_a_cancel = true;
  const v1::Episode e = Run();
  ExpectFoundBy(e, "west", "a0");
  ASSERT_EQ(e.parts_size(), 3);
  EXPECT_EQ(e.parts(0).state(), v1::EPISODE_STATE_CANCELLED);
  EXPECT_EQ(e.parts(2).robot(), "west");
  EXPECT_THAT(e.parts(2).waypoint_ids(), ::testing::ElementsAre("a0"));
  EXPECT_EQ(e.parts(2).state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_TRUE(std::any_of(e.events().begin(), e.events().end(), [](const v1::EpisodeEvent& ev) {
    return absl::StrContains(ev.message(), "west saw the nails at a0 as the search split again");
  }));
}

TEST_F(FleetSearchTest, ARobotThatDropsOutHasWhatItLeftSearchedByTheOther) {
  farm_.target_waypoint = "a3";  // in the west robot's share
  AddRobot("west", "a0", 20);
  AddRobot("east", "a9", 20);
  robots_[0]->die_after_stops = 1;
  const v1::Episode e = Run();
  ASSERT_NO_FATAL_FAILURE(ExpectFoundInTheSecondRound(e, "east", "a3"));
  EXPECT_THAT(e.parts(0).failure_reason(), HasSubstr("Socket closed"));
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

// A robot that has searched each place of its share goes on with second looks at them; the
// fleet calls it away to the first look at a place the other robot has yet to reach.
TEST_F(FleetSearchTest, ARobotTakingSecondLooksIsCalledAwayToWhereNobodyHasLooked) {
  farm_.target_waypoint = "a5";
  AddRobot("quick", "a0", 2);
  AddRobot("slow", "a9", 60);
  robots_[0]->second_looks = 1000;
  const v1::Episode e = Run();
  ASSERT_NO_FATAL_FAILURE(ExpectFoundInTheSecondRound(e, "quick", "a5"));
  EXPECT_EQ(e.parts(0).robot(), "quick");
  EXPECT_EQ(e.parts(0).state(), v1::EPISODE_STATE_CANCELLED);
}

// Its share's remembered places searched once, a robot goes back for second looks before the
// places of its share where nothing is remembered (as an orchestrator does): the fleet calls it
// away to the first look at a remembered place the other robot has yet to reach.
TEST_F(FleetSearchTest, ARobotGoingBackForASecondLookIsCalledAwayToALikelierFirstLook) {
  farm_ = LineFarm(10, "a6");
  NothingRememberedAt({"a1", "a2", "a3"});
  AddRobot("quick", "a0", 2);
  AddRobot("slow", "a9", 60);
  robots_[0]->second_looks = 1000;
  const v1::Episode e = Run();
  ASSERT_NO_FATAL_FAILURE(ExpectFoundInTheSecondRound(e, "quick", "a6"));
  EXPECT_EQ(e.parts(0).robot(), "quick");
  EXPECT_EQ(e.parts(0).state(), v1::EPISODE_STATE_CANCELLED);
}

// The fleet splits again while one robot is amid a stop's looks: it is called away once they
// end, and the find they make is the search's (not a stop cut short, searched again later).
TEST_F(FleetSearchTest, ARobotAmidItsLooksEndsThemBeforeTheSearchSplitsAgain) {
  farm_ = LineFarm(10, "a9");
  NothingRememberedAt({"a1", "a2", "a3"});
  // Quick's first looks take long enough (40 ms a stop) for the other to be amid its looks
  // (600 ms) when quick turns to second looks and the search would split again, on a loaded
  // machine too (at 2 ms a stop and 300 ms, one run in about 50 beside two evaluations cancelled
  // the other before it began its looks).
  AddRobot("quick", "a0", 40);
  AddRobot("looking", "a9", 1);
  robots_[0]->second_looks = 1000;
  robots_[1]->scan_ms = 600;
  const v1::Episode e = Run();
  ExpectFoundBy(e, "looking", "a9");
  ASSERT_EQ(e.parts_size(), 2);
  EXPECT_EQ(e.parts(0).state(), v1::EPISODE_STATE_CANCELLED);
  EXPECT_EQ(e.parts(1).round(), 1);
}

// The target's place was looked at once, by a robot that then dropped out, and the look missed
// it: once every place has been searched, the places searched only once by a robot that could
// not finish its share are looked at again before NOT_FOUND.
TEST_F(FleetSearchTest, APlaceSearchedOnceByARobotThatLeftIsLookedAtAgain) {
  std::atomic<int> misses{1};
  AddRobot("west", "a0", 40);
  AddRobot("east", "a9", 20);
  for (auto& robot : robots_) robot->target_misses = &misses;
  robots_[1]->die_after_stops = 3;  // a9, a8, then a7 (the look misses), then it dies
  const v1::Episode e = Run();
  ExpectFoundBy(e, "west", "a7");
  bool second_look = false;
  for (const v1::EpisodeEvent& event : e.events())
    second_look = second_look || absl::StrContains(event.message(), "a second look");
  EXPECT_TRUE(second_look);
  EXPECT_GE(e.parts(e.parts_size() - 1).round(), 3);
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
  EXPECT_EQ(events.back().objects_so_far(), 10);  // one memory, not one per robot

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
