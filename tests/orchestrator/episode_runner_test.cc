// The FindObject state machine against fakes of the robot and the services (the object memory is
// the real SQLite one): success, skipped stops, estop, lease loss, degraded reasoning, the give-up
// rule, the last-found prior and cancellation.
#include "services/orchestrator/core/episode_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "absl/strings/match.h"
#include "absl/time/clock.h"
#include "google/protobuf/util/time_util.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/orchestrator/fakes.h"

namespace losae::orchestrator {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using fakes::FakePerception;
using fakes::FakePlanning;
using fakes::FakeReasoning;
using fakes::FakeRobot;

class EpisodeRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = ::testing::TempDir() + "/runner-" + std::to_string(getpid()) + ".db";
    std::remove(path.c_str());
    memory_ = *ObjectMemory::Open(path);
    auto robot = std::make_unique<FakeRobot>();
    robot_ = robot.get();
    session_ = *RobotSession::Start(std::move(robot), {});
    perception_ = std::make_unique<FakePerception>();
    ASSERT_TRUE(fakes::RememberTheLine(*memory_).ok());
    reasoning_.scores = {{"hammer", 0.6}, {"bucket", 0.3}, {"hose", 0.1}};
  }

  // The belief as the fake reasoning scored it (no calibration): what the hand-computed orders and
  // times below assume. Without confirming finds: the fake perception hides a target within a
  // disc round its waypoint, not behind an object, so a second look from closer would not see
  // what the first did; the confirmation tests turn it on.
  static EpisodeConfig AsScored() {
    EpisodeConfig config;
    config.calibration = {};
    config.confirmation.enabled = false;
    // The exploration's memory throughout, as the beliefs computed by hand here assume, trusted
    // whole (its seconds of age, slower under a sanitizer, would take a little off each share).
    config.update_memory = false;
    config.memory_trust.half_life_hours = 1e9;
    return config;
  }
  v1::Episode Run(v1::FindObjectRequest request, EpisodeConfig config = AsScored()) {
    v1::Episode episode;
    episode.set_id("ep-test-" + std::to_string(++episodes_run_));
    *episode.mutable_request() = request;
    states_.clear();
    live_.clear();
    EpisodeRunner runner(
        {session_.get(), &reasoning_, &planning_, perception_.get(), memory_.get(), learned_.get()},
        config,
        [&](const v1::Episode& e) { states_.push_back(e.events(e.events_size() - 1).state()); },
        cancelled_, [&](const v1::EpisodeEvent& e) { live_.push_back(e); });
    return runner.Run(episode);
  }
  static v1::FindObjectRequest Request(const std::string& target = "nails") {
    v1::FindObjectRequest r;
    r.set_target_label(target);
    return r;
  }

  std::unique_ptr<ObjectMemory> memory_;
  std::unique_ptr<LearnedStore> learned_;  // null unless a test learns
  int episodes_run_ = 0;
  FakeRobot* robot_ = nullptr;
  std::unique_ptr<RobotSession> session_;
  FakeReasoning reasoning_;
  FakePlanning planning_;
  std::unique_ptr<FakePerception> perception_;
  std::atomic<bool> cancelled_{false};
  std::vector<v1::EpisodeState> states_;
  std::vector<v1::EpisodeEvent> live_;
};

TEST_F(EpisodeRunnerTest, FindsGraspsReturnsAndRemembersWhere) {
  perception_->target_waypoint = "w2";
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();
  EXPECT_TRUE(e.found());
  EXPECT_TRUE(e.grasped());
  EXPECT_EQ(e.found_waypoint_id(), "w2");
  ASSERT_EQ(e.stops_size(), 2);  // w1 (most likely, empty), then w2
  EXPECT_EQ(e.stops(0).waypoint_id(), "w1");
  EXPECT_FALSE(e.stops(0).found());
  EXPECT_TRUE(e.stops(1).found());
  EXPECT_EQ(robot_->grasps, 1);
  EXPECT_EQ(states_.back(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_NEAR(robot_->pose.x, 0, 1e-9) << "back at w0";
  // The hammer's 0.6 is shared by its one instance; the distribution sums to 1.
  double total = 0;
  for (const v1::ScoredObject& s : e.distribution()) total += s.probability();
  EXPECT_NEAR(total, 1.0, 1e-9);
  // The next search for nails weighs where they were found.
  perception_->target_waypoint = "";
  const v1::Episode next = Run(Request());
  bool prior = false;
  for (const v1::ScoredObject& s : next.distribution()) {
    if (absl::StrContains(s.label(), "where last found")) {
      prior = true;
      EXPECT_EQ(s.waypoint_id(), "w2");
      EXPECT_NEAR(s.probability(), 0.6, 0.01);
    }
  }
  EXPECT_TRUE(prior);
  EXPECT_EQ(next.stops(0).waypoint_id(), "w2") << "where it was last found comes first";
}

// Each finished episode teaches the next: the robot's pace (the fake walks 25 m/s, not the
// default 1 m/s) and, once enough searches succeeded on the farm, the belief's calibration.
TEST_F(EpisodeRunnerTest, AMisreadIsNotConfirmedByASecondLookAndTheSearchGoesOn) {
  perception_->target_waypoint = "w3";
  perception_->misread_waypoint = "w1";  // the hammer there, taken for the nails once
  perception_->misreads_left = 1;
  EpisodeConfig config = AsScored();
  config.confirmation.enabled = true;
  const v1::Episode e = Run(Request(), config);
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(e.found_waypoint_id(), "w3");
  EXPECT_NEAR(e.found_position().x(), 15.8, 1e-9);
  EXPECT_EQ(e.unconfirmed_finds(), 1);
  ASSERT_GT(e.stops_size(), 0);
  EXPECT_EQ(e.stops(0).waypoint_id(), "w1");
  EXPECT_FALSE(e.stops(0).found());
  ASSERT_EQ(e.stops(0).unconfirmed_size(), 1);
  EXPECT_NEAR(e.stops(0).unconfirmed(0).position_map().x(), 5.8, 1e-9);
  // The second look was taken from closer, on the line to where the first saw it from.
  bool looked_closer = false;
  for (const geometry::Vec3& c : perception_->cameras)
    looked_closer |= std::hypot(c.x - 5.8, c.y - 0.3) < 2.0 && c.x > 4.0 && c.x < 5.5;
  EXPECT_TRUE(looked_closer);
  bool said = false;
  for (const v1::EpisodeEvent& event : e.events())
    said |= absl::StrContains(event.message(), "not the nails: seen there again in 0 of 2 frames");
  EXPECT_TRUE(said);
}

// A crate beside the nails hides them from the second look's side: a thing beside the candidate
// is not what it was read from (as a look-alike read right from close would be), so the view
// that first saw the nails is taken again, and sees them.
TEST_F(EpisodeRunnerTest, AThingBesideTheTargetThatHidesItFromCloserDoesNotRejectIt) {
  perception_->target_waypoint = "w1";
  perception_->box_beside_target = true;
  EpisodeConfig config = AsScored();
  config.confirmation.enabled = true;
  const v1::Episode e = Run(Request(), config);
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();
  EXPECT_EQ(e.found_waypoint_id(), "w1");
  EXPECT_EQ(e.unconfirmed_finds(), 0);
  // The crate read as the very thing the candidate was: a misread, rejected, never found.
  perception_->first_seen_from.reset();
  config.confirmation.same_thing_m = 0.2;
  const v1::Episode strict = Run(Request(), config);
  EXPECT_NE(strict.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_GE(strict.unconfirmed_finds(), 1);
}

// A second look that cannot see the target rejects it; the place is not checked again at that
// visit, but a later visit that sees the target there looks again, and finds it.
TEST_F(EpisodeRunnerTest, ATargetRejectedOnceIsCheckedAgainAtALaterVisit) {
  perception_->target_waypoint = "w1";
  perception_->blind_after_first_sight = 6;
  EpisodeConfig config = AsScored();
  config.confirmation.enabled = true;
  const v1::Episode e = Run(Request(), config);
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();
  EXPECT_EQ(e.found_waypoint_id(), "w1");
  EXPECT_EQ(e.unconfirmed_finds(), 1);
  int visits_to_w1 = 0;
  for (const v1::StopResult& stop : e.stops()) visits_to_w1 += stop.waypoint_id() == "w1";
  EXPECT_GE(visits_to_w1, 2) << "found at a later visit";
  // One rejection for the episode: every later frame of it is ignored.
  perception_->blind_left.reset();
  config.confirmation.rejections_per_place = 1;
  const v1::Episode blind = Run(Request(), config);
  EXPECT_EQ(blind.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_EQ(blind.unconfirmed_finds(), 1);
}

// Every look tells the memory what it showed: the target where it was found, and an object nobody
// remembered that stood in the frames, each kept with the stop that saw it.
TEST_F(EpisodeRunnerTest, TheSearchsLooksAddWhatTheySawToTheMemory) {
  perception_->target_waypoint = "w3";
  perception_->moved_object = geometry::Vec3{5.5, 1.2, 0.2};  // a drill by w1
  EpisodeConfig config = AsScored();
  config.update_memory = true;
  const size_t before = memory_->List()->size();
  const v1::Episode e = Run(Request(), config);
  ASSERT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();
  int added = 0;
  for (const v1::StopResult& stop : e.stops()) added += stop.memory().added();
  EXPECT_EQ(added, 2);
  const std::vector<MemoryObject> after = *memory_->List();
  EXPECT_EQ(after.size(), before + 2);
  bool drill = false, nails = false;
  for (const MemoryObject& o : after) {
    drill |= o.label == "drill" && std::hypot(o.position.x - 5.5, o.position.y - 1.2) < 0.01;
    nails |= o.label == "nails" && o.waypoint_id == "w3";
  }
  EXPECT_TRUE(drill);
  EXPECT_TRUE(nails);
  // Off, the memory stays the exploration's.
  config.update_memory = false;
  (void)Run(Request(), config);
  EXPECT_EQ(memory_->List()->size(), before + 2);
}

TEST_F(EpisodeRunnerTest, WithoutConfirmationTheMisreadIsTheFind) {
  perception_->target_waypoint = "w3";
  perception_->misread_waypoint = "w1";
  perception_->misreads_left = 1;
  const v1::Episode e = Run(Request());  // AsScored: no confirmation
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(e.found_waypoint_id(), "w1");  // the wrong place: a false find
  EXPECT_EQ(e.unconfirmed_finds(), 0);
}

TEST_F(EpisodeRunnerTest, LearnsTheRobotsPaceAndTheFarmsCalibrationFromFinishedEpisodes) {
  const std::string path = ::testing::TempDir() + "/learned-" + std::to_string(getpid()) + ".db";
  std::remove(path.c_str());
  learned_ = *LearnedStore::Open(path);
  robot_->step_time = absl::Milliseconds(20);
  EpisodeConfig config = AsScored();
  config.calibration_min_episodes = 2;
  config.robot_key = "spot-1";
  perception_->target_waypoint = "w2";
  const v1::Episode first = Run(Request(), config);
  ASSERT_EQ(first.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(first.time_model().walks(), 0);
  EXPECT_DOUBLE_EQ(first.time_model().walk_speed_mps(), 1.0);
  EXPECT_EQ(first.calibration().episodes(), 0);
  const v1::Episode second = Run(Request(), config);
  EXPECT_GT(second.time_model().walks(), 0);
  EXPECT_GT(second.time_model().scans(), 0);
  EXPECT_EQ(second.time_model().finds(), 1);
  EXPECT_GT(second.time_model().walk_speed_mps(), 1.2) << "faster than the default";
  EXPECT_EQ(second.calibration().episodes(), 0) << "one sample: the global calibration";
  const v1::Episode third = Run(Request(), config);
  EXPECT_EQ(third.calibration().episodes(), 2) << "the farm's own, from the two before";
  // And its tail: two finds at the first look by a remembered object take the priors' tenths
  // down by two of twenty-two.
  EXPECT_EQ(first.calibration().tail_episodes(), 0);
  EXPECT_DOUBLE_EQ(first.calibration().miss_rate(), config.search.time.miss_rate);
  EXPECT_DOUBLE_EQ(first.calibration().unremembered_mass(), config.search.unremembered_mass);
  EXPECT_EQ(third.calibration().tail_episodes(), 2);
  EXPECT_NEAR(third.calibration().miss_rate(), 20 * config.search.time.miss_rate / 22, 1e-12);
  EXPECT_NEAR(third.calibration().unremembered_mass(), 20 * config.search.unremembered_mass / 22,
              1e-12);
  config.learn_calibration = false;
  config.robot_key = "spot-3";  // its times go elsewhere
  EXPECT_EQ(Run(Request(), config).calibration().episodes(), 0) << "the global one, and no sample";
  config.learn_calibration = true;
  config.robot_key = "spot-1";
  // Another robot on the same store starts from the defaults.
  config.robot_key = "spot-2";
  EXPECT_EQ(Run(Request(), config).time_model().walks(), 0);
  // And everything learned survives a restart of the orchestrator.
  learned_ = *LearnedStore::Open(path);
  config.robot_key = "spot-1";
  const v1::Episode restarted = Run(Request(), config);
  EXPECT_GT(restarted.time_model().walks(), third.time_model().walks());
  // With learning off, the defaults price the episode and nothing is added.
  config.learn_times = false;
  EXPECT_DOUBLE_EQ(Run(Request(), config).time_model().walk_speed_mps(), 1.0);
  config.learn_times = true;
  const v1::Episode fifth = Run(Request(), config);
  EXPECT_EQ(fifth.time_model().walks(),
            restarted.time_model().walks() +
                (restarted.time_model().walks() - third.time_model().walks()));
  EXPECT_EQ(fifth.time_model().eta_episodes(), 0) << "four ETAs kept: no correction yet";
  // After five finished episodes the ETA is corrected by how the first estimates fared.
  const v1::Episode sixth = Run(Request(), config);
  EXPECT_EQ(sixth.time_model().eta_episodes(), 5);
  EXPECT_GT(sixth.time_model().eta_median_factor(), 0);
  EXPECT_GE(sixth.time_model().eta_p90_factor(), 0);
}

// An instant simulator's clock measures the computer: with the robot's times not learned, the ETA
// is corrected against what the time model prices the episode's work at (its walks at the walking
// speed, its looks, the walk-up), kept apart from the robot's records by the clock.
TEST_F(EpisodeRunnerTest, WithoutLearnedTimesTheEtaIsCorrectedAgainstWhatTheModelPriced) {
  const std::string path = ::testing::TempDir() + "/priced-" + std::to_string(getpid()) + ".db";
  std::remove(path.c_str());
  learned_ = *LearnedStore::Open(path);
  EpisodeConfig config = AsScored();
  config.robot_key = "spot-1";
  config.learn_times = false;
  perception_->target_waypoint = "w2";
  v1::Episode e;
  for (int i = 0; i < 6; ++i) {
    e = Run(Request(), config);
    ASSERT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  }
  EXPECT_EQ(e.time_model().eta_episodes(), 5);
  absl::StatusOr<std::vector<search::EtaRecord>> priced =
      learned_->EtaRecords("spot-1 (priced by the time model)", 10);
  ASSERT_TRUE(priced.ok()) << priced.status();
  ASSERT_EQ(priced->size(), 6u);
  // After the first (from the start) the same search from where the last one ended: the same
  // price, a walk of metres at 1 m/s, a scan of seconds and the 20 s walk-up, where the clock
  // took milliseconds.
  for (size_t i = 0; i < priced->size(); ++i) {
    EXPECT_GT((*priced)[i].actual_s, config.search.time.find_seconds) << i;
    if (i > 0) {
      EXPECT_NEAR((*priced)[i].actual_s, (*priced)[1].actual_s, 1e-9) << i;
    }
  }
  std::vector<double> ratios;
  for (size_t i = 0; i < 5; ++i) ratios.push_back((*priced)[i].actual_s / (*priced)[i].median_s);
  std::sort(ratios.begin(), ratios.end());
  EXPECT_NEAR(e.time_model().eta_median_factor(), ratios[2], 1e-9);
  EXPECT_TRUE(learned_->EtaRecords("spot-1", 10)->empty()) << "nothing by the clock";
}

// The orchestrator's default calibration (the development farms' fit) sharpens the scores before
// the search: the hammer's 0.6 weighs more, and the episode says how it was calibrated.
TEST_F(EpisodeRunnerTest, TheBeliefIsCalibratedBeforeTheSearch) {
  perception_->target_waypoint = "w1";
  EpisodeConfig config;
  config.memory_trust.half_life_hours = 1e9;  // the memory's seconds of age take nothing off
  const v1::Episode e = Run(Request(), config);
  ASSERT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_DOUBLE_EQ(e.calibration().exponent(), search::DevelopmentCalibration().exponent);
  EXPECT_EQ(e.calibration().episodes(), 0);
  double hammer = 0, total = 0;
  for (const v1::ScoredObject& s : e.distribution()) {
    total += s.probability();
    if (s.label() == "hammer") hammer = s.probability();
  }
  EXPECT_NEAR(total, 1.0, 1e-9);
  EXPECT_GT(hammer, 0.7);
}

// A week unseen, the bucket counts half as a neighbour; the half it loses is not given to the
// other neighbours but to the places nothing remembered points at, and the worker is told.
TEST_F(EpisodeRunnerTest, ANeighbourNotSeenForAWeekCountsHalfAndTheRestGoesToTheUnremembered) {
  ASSERT_TRUE(memory_->Clear().ok());
  for (auto [label, w, age] : std::vector<std::tuple<const char*, const char*, absl::Duration>>{
           {"hammer", "w1", absl::ZeroDuration()},
           {"bucket", "w2", absl::Hours(168)},
           {"hose", "w3", absl::ZeroDuration()}}) {
    Sighting s;
    s.label = label;
    s.waypoint_id = w;
    s.position = {5.0 * (w[1] - '0') + 0.8, 0.3, 0.5};
    s.time = absl::Now() - age;
    ASSERT_TRUE(memory_->Record(s, 0.4).ok());
  }
  perception_->target_waypoint = "w1";
  EpisodeConfig config = AsScored();
  config.memory_trust = {};  // halved per 168 h, per miss
  const v1::Episode e = Run(Request(), config);
  ASSERT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  std::map<std::string, double> p;
  for (const v1::ScoredObject& s : e.distribution()) p[s.label()] = s.probability();
  EXPECT_NEAR(p["hammer"], 0.6, 1e-3);
  EXPECT_NEAR(p["bucket"], 0.15, 1e-3);
  EXPECT_NEAR(p["hose"], 0.1, 1e-3);
  bool told = false;
  for (const v1::EpisodeEvent& event : e.events())
    told = told || absl::StrContains(event.message(), "15% of it on neighbours that may have moved");
  EXPECT_TRUE(told);
  // Trusted whatever its age, it keeps its share (where the nails were just found left out).
  EpisodeConfig ageless = AsScored();
  ageless.memory_trust.half_life_hours = 1e9;
  ageless.found_prior_weight = 0;
  const v1::Episode trusted = Run(Request(), ageless);
  std::map<std::string, double> q;
  for (const v1::ScoredObject& s : trusted.distribution()) q[s.label()] = s.probability();
  EXPECT_NEAR(q["bucket"], 0.3, 1e-3);
}

// What the tablet draws: every event has the robot's pose, the stop, the route and stops ahead and
// the seconds left; walks add live events, at most one per period, that the episode does not keep.
TEST_F(EpisodeRunnerTest, EventsCarryTheLiveMapAndWalksReportAtMostOncePerPeriod) {
  perception_->target_waypoint = "w3";
  robot_->step_time = absl::Milliseconds(20);  // 5 m in 200 ms
  EpisodeConfig config = AsScored();
  config.live_event_period = absl::Milliseconds(50);
  config.search.time.scan_seconds_per_object = 6;  // the hand computation's, below
  config.search.looks.look_around_shelf_m = 0;       // and its look round of three rings
  const v1::Episode e = Run(Request(), config);
  ASSERT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();

  const v1::EpisodeEvent* first_walk = nullptr;
  const v1::EpisodeEvent* first_scan = nullptr;
  for (const v1::EpisodeEvent& event : e.events()) {
    EXPECT_FALSE(event.live()) << "the episode keeps no live event";
    if (event.state() == v1::EPISODE_STATE_NAVIGATING && first_walk == nullptr) first_walk = &event;
    if (event.state() == v1::EPISODE_STATE_SCANNING && first_scan == nullptr) first_scan = &event;
  }
  ASSERT_NE(first_walk, nullptr);
  EXPECT_EQ(first_walk->current_waypoint_id(), "w1");
  ASSERT_EQ(first_walk->route_ahead_size(), 1);
  EXPECT_EQ(first_walk->route_ahead(0).id(), "w1");
  EXPECT_DOUBLE_EQ(first_walk->route_ahead(0).x(), 5.0);
  // Everything left if nothing is found: the plan's w2 and w3, then the coverage tail by gain per
  // second: w1's side views (its miss chance), then w2's and w3's, each with a look round, and
  // last a look round the start w0 (nothing remembered there).
  std::vector<std::string> ahead;
  for (const v1::Waypoint& w : first_walk->stops_ahead()) ahead.push_back(w.id());
  EXPECT_EQ(ahead, (std::vector<std::string>{"w2", "w3", "w1", "w2", "w3", "w0"}));
  ASSERT_TRUE(first_walk->has_robot_pose());
  EXPECT_DOUBLE_EQ(first_walk->robot_pose().x(), 0.0);
  // A tenth of the belief lies by no remembered object, 0.025 round each of the 4 waypoints; by
  // the objects of w1, w2, w3: 0.54, 0.27, 0.09; each seen 9 times in 10. 5 m legs, one object
  // each (5 + 10 s); a look round 19 s (4 + 20 views at 6/8 s), the side views 14.504 s
  // (0.9 m·(1 + 2 sin 1.1) + 2 looks of 6 s); a find takes 20 s to walk up and grasp; home from
  // w1, w2, w3 is 5, 10, 15 m: the outcomes end at 40 s (0.486), 60 (0.243), 80 (0.081),
  // 113.504 (w1 again, 10 m back, 0.054 + 0.025 seen 9 in 10: 0.0711), 157.008 (w2: 0.0468),
  // 200.512 (w3: 0.0306), and 199.512 (w0 unfound: 0.019; found 0.0225 at 219.512). Their mass
  // passes half at 60 s and nine tenths at 157.008 s: the median and the 90th percentile.
  ASSERT_TRUE(first_walk->has_seconds_left());
  EXPECT_NEAR(first_walk->seconds_left(), 60.0, 1e-3);
  EXPECT_NEAR(first_walk->seconds_left_p90(), 157.008, 1e-3);
  // Give or take: the outcomes' mean distance from 60 s, 0.486·20 + 0.081·20 + 0.0711·53.504 +
  // 0.0468·97.008 + 0.0306·140.512 + 0.019·139.512 + 0.0225·159.512.
  EXPECT_NEAR(first_walk->seconds_left_expected_error(), 30.22, 0.05);
  ASSERT_NE(first_scan, nullptr);
  ASSERT_EQ(first_scan->looking_at_size(), 1);
  EXPECT_EQ(first_scan->looking_at(0).label(), "hammer");
  EXPECT_EQ(first_scan->looking_at(0).object_id().substr(0, 1), "o");
  EXPECT_EQ(first_scan->route_ahead_size(), 0) << "at the stop";
  EXPECT_DOUBLE_EQ(e.events(e.events_size() - 1).seconds_left(), 0);

  // Three legs out and 15 m back, 200 ms each way per 5 m: several live events per leg.
  ASSERT_GE(live_.size(), 8u);
  for (size_t i = 0; i < live_.size(); ++i) {
    const v1::EpisodeEvent& event = live_[i];
    EXPECT_TRUE(event.live());
    ASSERT_TRUE(event.has_robot_pose());
    ASSERT_TRUE(event.has_seconds_left());
    if (i == 0) continue;
    const v1::EpisodeEvent& before = live_[i - 1];
    EXPECT_GE(
        google::protobuf::util::TimeUtil::DurationToMilliseconds(event.time() - before.time()), 49);
    if (event.current_waypoint_id() != before.current_waypoint_id()) continue;
    // Along one walk: the robot moves toward the stop, and less is left of the walk and of time.
    const double goal = 5.0 * (event.current_waypoint_id()[1] - '0');
    EXPECT_LT(std::abs(goal - event.robot_pose().x()), std::abs(goal - before.robot_pose().x()));
    EXPECT_LT(event.seconds_left(), before.seconds_left());
    EXPECT_GE(event.distance_walked(), before.distance_walked());
    ASSERT_GT(event.route_ahead_size(), 0);
    EXPECT_EQ(event.route_ahead(event.route_ahead_size() - 1).id(), event.current_waypoint_id());
  }
  EXPECT_EQ(live_.back().current_waypoint_id(), "w0") << "the last walk is home";
}

TEST_F(EpisodeRunnerTest, AStopThatCannotBeReachedIsSkippedAndRecorded) {
  perception_->target_waypoint = "w2";
  robot_->fail_navigation_to["w1"] = 2;  // the retry fails too
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  ASSERT_GE(e.stops_size(), 2);
  EXPECT_TRUE(e.stops(0).skipped());
  EXPECT_TRUE(absl::StrContains(e.stops(0).skip_reason(), "path blocked"));
  // One failure only: the retry gets there.
  robot_->fail_navigation_to["w1"] = 1;
  perception_->target_waypoint = "w1";
  EXPECT_EQ(Run(Request("drill")).stops(0).skipped(), false);
}

TEST_F(EpisodeRunnerTest, AnEstopFailsTheEpisodeAtOnce) {
  robot_->estop = true;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(e.failure_reason(), "estopped");
  EXPECT_EQ(e.stops_size(), 0);
}

TEST_F(EpisodeRunnerTest, ALostLeaseIsTakenAgainOnce) {
  perception_->target_waypoint = "w1";
  robot_->lease_lost = true;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(robot_->reacquires, 1);
}

TEST_F(EpisodeRunnerTest, ALeaseSomeoneElseHoldsFailsTheEpisodeWithThatReason) {
  robot_->lease_lost = true;
  robot_->lease_held_elsewhere = true;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(e.failure_reason(), "lease lost");
  EXPECT_EQ(robot_->reacquires, 1);
  EXPECT_EQ(e.stops_size(), 0);
}

TEST_F(EpisodeRunnerTest, PerceptionDownFailsTheEpisodeInsteadOfSearchingBlind) {
  perception_->target_waypoint = "w3";
  perception_->down = true;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(e.failure_reason(), "perception unavailable");
  EXPECT_TRUE(e.degraded());
  ASSERT_EQ(e.stops_size(), 3);  // three stops in a row unanswered
  for (const v1::StopResult& stop : e.stops()) {
    EXPECT_TRUE(stop.skipped());
    EXPECT_TRUE(absl::StrContains(stop.skip_reason(), "perception unavailable"))
        << stop.skip_reason();
  }
}

TEST_F(EpisodeRunnerTest, LosingLocalizationWithoutAFiducialFailsWithoutCountingTheStopSearched) {
  perception_->target_waypoint = "w3";
  robot_->lose_localization_at = "w1";
  robot_->fiducial_in_view = false;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(e.failure_reason(), "not localized");
  EXPECT_THAT(e.events(e.events_size() - 1).message(),
              HasSubstr("localizing again at the nearest fiducial failed"));
  EXPECT_EQ(robot_->relocalizations, 1);
  ASSERT_GT(e.stops_size(), 0);
  EXPECT_TRUE(e.stops(e.stops_size() - 1).skipped());
  // Carried to a fiducial: the next search localizes there first and finds the target.
  robot_->lose_localization_at.clear();
  robot_->fiducial_in_view = true;
  const v1::Episode next = Run(Request());
  EXPECT_EQ(next.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events(next.events_size() - 1).message();
  EXPECT_EQ(robot_->relocalizations, 2);
}

TEST_F(EpisodeRunnerTest, LosingLocalizationNearAFiducialLocalizesAgainAndGoesOn) {
  perception_->target_waypoint = "w3";
  robot_->lose_localization_at = "w1";
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();
  EXPECT_EQ(e.found_waypoint_id(), "w3");
  EXPECT_EQ(robot_->relocalizations, 1);
}

TEST_F(EpisodeRunnerTest, ARebootMidSearchLogsInAgainAndTheSearchGoesOn) {
  perception_->target_waypoint = "w3";
  robot_->reboot_at = "w1";
  const int connects = robot_->connects;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();
  EXPECT_EQ(robot_->connects, connects + 1);
  EXPECT_GE(robot_->power_ons, 1);
}

TEST_F(EpisodeRunnerTest, ARebootAfterWhichTheRobotCannotBeReachedFailsWithTheRealCause) {
  perception_->target_waypoint = "w3";
  robot_->reboot_at = "w1";
  robot_->connect_fails = true;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_THAT(e.events(e.events_size() - 1).message(), HasSubstr("logging in again failed"));
  EXPECT_THAT(e.events(e.events_size() - 1).message(), HasSubstr("connection refused"));
}

// Outcomes by evidence: a robot that cannot look or cannot move does not say "not found".
TEST_F(EpisodeRunnerTest, ABlindRobotFailsCameraUnavailableAfterThreeStops) {
  perception_->target_waypoint = "w3";
  robot_->camera_broken = true;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(e.failure_reason(), "camera unavailable");
  EXPECT_TRUE(e.degraded());
  ASSERT_EQ(e.stops_size(), 3);
  for (const v1::StopResult& stop : e.stops()) {
    EXPECT_TRUE(stop.skipped());
    EXPECT_GT(stop.views(), 0);
    EXPECT_EQ(stop.images(), 0);
  }
}

TEST_F(EpisodeRunnerTest, ARobotThatCannotMoveFailsInsteadOfNotFound) {
  robot_->dies_on_first_walk = true;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(e.failure_reason(), "robot unreachable");
  EXPECT_EQ(e.stops_size(), 3);
}

TEST_F(EpisodeRunnerTest, AnAbsentTargetWithOneStopUnreachedIsFailedNotNotFound) {
  robot_->fail_navigation_to["w2"] = 100;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_FAILED) << e.events(e.events_size() - 1).message();
  EXPECT_EQ(e.failure_reason(), "navigation failed");
  EXPECT_THAT(e.events(e.events_size() - 1).message(), HasSubstr("navigation failed at 1 of 4 places"));
  EXPECT_THAT(e.unsearched_waypoint_ids(), ::testing::Contains("w2"));
  // Every place reached and looked at: then it is not there.
  robot_->fail_navigation_to.clear();
  const v1::Episode all = Run(Request());
  EXPECT_EQ(all.state(), v1::EPISODE_STATE_NOT_FOUND);
  for (const v1::StopResult& stop : all.stops()) {
    EXPECT_GT(stop.images(), 0);
    EXPECT_EQ(stop.images_read(), stop.images());
  }
}

TEST_F(EpisodeRunnerTest, WithoutReasoningTheSearchGoesOnOnUniformProbabilities) {
  reasoning_.down = true;
  perception_->target_waypoint = "w3";
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_TRUE(e.degraded());
  for (const v1::ScoredObject& s : e.distribution()) EXPECT_NEAR(s.probability(), 1.0 / 3, 1e-9);
}

TEST_F(EpisodeRunnerTest, GivesUpOnceTheSearchedStopsHoldTheStopMass) {
  v1::FindObjectRequest r = Request();
  r.set_stop_mass(0.85);
  const v1::Episode e = Run(r);
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_NOT_FOUND);
  // 0.6 + 0.3 ≥ 0.85: the hose's stop is never visited, in the first pass nor in the second (the
  // same two stops again, for side views).
  ASSERT_EQ(e.stops_size(), 4);
  for (const v1::StopResult& stop : e.stops()) EXPECT_NE(stop.waypoint_id(), "w3");
  // With re-planning each empty stop triggers a new plan.
  r.set_replan(true);
  const int calls = planning_.calls;
  const v1::Episode replanned = Run(r);
  EXPECT_EQ(replanned.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_GT(planning_.calls - calls, 1);
  EXPECT_GT(replanned.plans_size(), 1);
}

TEST_F(EpisodeRunnerTest, SideViewsWaitForASecondPassOverTheStopsSearchedInVain) {
  perception_->target_waypoint = "w3";  // the least likely stop, the target behind its hose
  perception_->hidden_from_waypoint = true;
  EpisodeConfig second_pass = AsScored();
  second_pass.search.side_views = search::SideViews::kSecondPass;
  const v1::Episode e = Run(Request(), second_pass);
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  // First pass: w1, w2, w3 from their waypoints, all empty; then what is left by gain per second
  // (one plan only): w1's side views, w2's, and w3's find it (each with a look round).
  std::vector<std::string> stops;
  for (const v1::StopResult& stop : e.stops()) stops.push_back(stop.waypoint_id());
  ASSERT_EQ(stops, (std::vector<std::string>{"w1", "w2", "w3", "w1", "w2", "w3"}));
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(e.stops(i).found()) << i;
  EXPECT_TRUE(e.stops(5).found());
  EXPECT_EQ(e.plans_size(), 1);
  EXPECT_EQ(e.found_waypoint_id(), "w3");
  EXPECT_EQ(e.end_reason(), v1::END_REASON_FOUND);

  // Where it was just found must not steer the runs below.
  EpisodeConfig no_prior = AsScored();
  no_prior.found_prior_weight = 0;
  // When worth it (the default): at w3, the least likely stop, a missed look would be taken up
  // again only after w1's and w2's side views, the order the coverage tail goes in; so its own
  // come at once and find it at the first visit.
  const v1::Episode worth_it = Run(Request(), no_prior);
  EXPECT_EQ(worth_it.state(), v1::EPISODE_STATE_SUCCEEDED);
  ASSERT_EQ(worth_it.stops_size(), 3);
  EXPECT_EQ(worth_it.stops(2).waypoint_id(), "w3");
  EXPECT_TRUE(worth_it.stops(2).side_views());
  EXPECT_TRUE(worth_it.stops(2).found());
  // At every stop: found at the first visit of w3, after the side views of w1 and w2.
  EpisodeConfig every_stop = no_prior;
  every_stop.search.side_views = search::SideViews::kEveryStop;
  const v1::Episode eager = Run(Request(), every_stop);
  EXPECT_EQ(eager.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(eager.stops_size(), 3);

  // Never: the hidden target is not found, after every place (each waypoint looked round too).
  EpisodeConfig never = no_prior;
  never.search.side_views = search::SideViews::kNever;
  const v1::Episode blind = Run(Request(), never);
  EXPECT_EQ(blind.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_EQ(blind.stops_size(), 7);
  EXPECT_EQ(blind.end_reason(), v1::END_REASON_COVERAGE_COMPLETE);
  EXPECT_EQ(blind.unsearched_waypoint_ids_size(), 0);

  // A target in plain sight is found in the first pass, without a single side view.
  perception_->hidden_from_waypoint = false;
  const v1::Episode plain = Run(Request(), no_prior);
  EXPECT_EQ(plain.state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(plain.stops_size(), 3);
  EXPECT_EQ(plain.plans_size(), 1);
}

// The coverage rule end to end in the state machine: the scorer puts nothing on the start, w0,
// where nothing is remembered, and the target lies there; the search still finds it, last.
TEST_F(EpisodeRunnerTest, ATargetWhereTheBeliefPutsNothingIsStillFound) {
  perception_->target_waypoint = "w0";
  EpisodeConfig config = AsScored();
  config.found_prior_weight = 0;
  const v1::Episode e = Run(Request(), config);
  ASSERT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();
  EXPECT_EQ(e.found_waypoint_id(), "w0");
  EXPECT_EQ(e.end_reason(), v1::END_REASON_FOUND);
  bool looked_round = false;
  for (const v1::EpisodeEvent& event : e.events())
    looked_round |= absl::StrContains(event.message(), "at w0 all round");
  EXPECT_TRUE(looked_round);
  // Remembered places only: w0 is never searched, and the episode says so.
  v1::FindObjectRequest remembered = Request();
  remembered.set_coverage(v1::COVERAGE_REMEMBERED_PLACES);
  const v1::Episode narrow = Run(remembered, config);
  EXPECT_EQ(narrow.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_EQ(narrow.end_reason(), v1::END_REASON_COVERAGE_COMPLETE);
  EXPECT_EQ(narrow.unsearched_waypoint_ids_size(), 0);
  for (const v1::StopResult& stop : narrow.stops()) EXPECT_NE(stop.waypoint_id(), "w0");
}

// A drill carried to w0 after the exploration, the nails behind it: the look round w0 sees the
// drill, which nothing remembered there explains, and looks at it from beside.
TEST_F(EpisodeRunnerTest, WhatALookRoundSeesThatNothingRememberedExplainsIsLookedAtFromBeside) {
  perception_->target_waypoint = "w0";
  perception_->hidden_from_waypoint = true;  // out of sight from the waypoint itself
  EpisodeConfig config = AsScored();
  config.found_prior_weight = 0;
  config.search.side_views = search::SideViews::kNever;
  const v1::Episode unseen = Run(Request(), config);
  EXPECT_EQ(unseen.state(), v1::EPISODE_STATE_NOT_FOUND) << "nothing to look beside";
  perception_->moved_object = geometry::Vec3{0.8, 0.3, 0.0};
  const v1::Episode e = Run(Request(), config);
  ASSERT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << e.events(e.events_size() - 1).message();
  EXPECT_EQ(e.found_waypoint_id(), "w0");
  EXPECT_TRUE(e.stops(e.stops_size() - 1).looked_around());
}

TEST_F(EpisodeRunnerTest, DistanceAndTimeBudgetsEndTheSearchAndListThePlacesLeft) {
  v1::FindObjectRequest r = Request();
  r.set_max_distance_m(7);  // w1 is 5 m away, w2 10
  EpisodeConfig config = AsScored();
  config.found_prior_weight = 0;
  const v1::Episode e = Run(r, config);
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_EQ(e.end_reason(), v1::END_REASON_BUDGET);
  ASSERT_EQ(e.stops_size(), 2);  // w1, w2: the budget is checked before each walk
  std::vector<std::string> left(e.unsearched_waypoint_ids().begin(),
                                e.unsearched_waypoint_ids().end());
  EXPECT_EQ(left, (std::vector<std::string>{"w0", "w3"}));
  EXPECT_TRUE(absl::StrContains(e.events(e.events_size() - 1).message(), "budget"))
      << e.events(e.events_size() - 1).message();
  EXPECT_TRUE(absl::StrContains(e.events(e.events_size() - 1).message(), "never searched: w0, w3"));
  // A time budget spent before the first walk: nothing is searched, and the episode says so.
  v1::FindObjectRequest hurried = Request();
  hurried.set_max_seconds(1e-9);
  const v1::Episode late = Run(hurried, config);
  EXPECT_EQ(late.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_EQ(late.end_reason(), v1::END_REASON_BUDGET);
  EXPECT_EQ(late.stops_size(), 0);
  EXPECT_EQ(late.unsearched_waypoint_ids_size(), 4);
  EXPECT_TRUE(absl::StrContains(late.events(late.events_size() - 1).message(), "s passed (budget"))
      << late.events(late.events_size() - 1).message();
}

TEST_F(EpisodeRunnerTest, WhenWorthItTheSideViewsComeAtOnceAtALikelyStopFarFromTheRest) {
  perception_->target_waypoint = "w1";  // the likeliest stop (0.6), the target behind its hammer
  perception_->hidden_from_waypoint = true;
  EpisodeConfig config = AsScored();
  config.found_prior_weight = 0;
  config.search.side_views = search::SideViews::kWhenWorthIt;
  // The search is back at w1 40 s after missing there (w2, w3 and the walk back), and a
  // missed look leaves w1 0.13 likely: 5 s saved on average, against 13 s of side views wasted
  // when it is elsewhere (0.87 × 14.5 s). They wait for the second pass, as under second_pass.
  const v1::Episode walking = Run(Request(), config);
  EXPECT_EQ(walking.state(), v1::EPISODE_STATE_SUCCEEDED);
  ASSERT_EQ(walking.stops_size(), 4);
  EXPECT_TRUE(walking.stops(3).found());
  EXPECT_EQ(walking.stops(3).waypoint_id(), "w1");
  // With a minute to set up each stop's scan, coming back takes 152 s: they come at once, and the
  // first visit finds it.
  config.search.time.scan_seconds_per_stop = 60;
  const v1::Episode slow = Run(Request(), config);
  EXPECT_EQ(slow.state(), v1::EPISODE_STATE_SUCCEEDED);
  ASSERT_EQ(slow.stops_size(), 1);
  EXPECT_TRUE(slow.stops(0).found());
  EXPECT_EQ(slow.plans_size(), 1);
  EXPECT_THAT(slow.stops(0).side_view_labels(), ElementsAre("hammer"));
  // A rake beside the hammer that the belief gives nothing: the side views are the hammer's only
  // (the rake's would be priced in vain), and they still find it.
  Sighting rake;
  rake.label = "rake";
  rake.waypoint_id = "w1";
  rake.position = {5.8, -0.6, 0.0};
  rake.time = absl::Now();
  ASSERT_TRUE(memory_->Record(rake, 0.4).ok());
  reasoning_.scores["rake"] = 0.0;
  const v1::Episode beside_one = Run(Request(), config);
  EXPECT_EQ(beside_one.state(), v1::EPISODE_STATE_SUCCEEDED);
  ASSERT_EQ(beside_one.stops_size(), 1);
  EXPECT_TRUE(beside_one.stops(0).found());
  EXPECT_THAT(beside_one.stops(0).side_view_labels(), ElementsAre("hammer"));
}

TEST_F(EpisodeRunnerTest, AnObjectFarFromItsWaypointIsLookedAtFromWithinReach) {
  // A rake 2 m beyond w2's waypoint: the robot walks to within scan_within_m of it before looking;
  // the bucket, 0.85 m away, it looks at from nearly where it stands.
  Sighting rake;
  rake.label = "rake";
  rake.waypoint_id = "w2";
  rake.position = {12.0, 0.0, 0.0};
  rake.time = absl::Now();
  ASSERT_TRUE(memory_->Record(rake, 0.4).ok());
  reasoning_.scores = {{"hammer", 0.1}, {"bucket", 0.3}, {"rake", 0.5}, {"hose", 0.1}};
  perception_->target_waypoint = "w2";
  perception_->hidden_from_waypoint = true;  // not in view from within 0.7 m of the waypoint
  EpisodeConfig config = AsScored();
  config.found_prior_weight = 0;
  config.search.side_views = search::SideViews::kNever;
  config.search.looks.within_m = 0.8;
  const v1::Episode near = Run(Request(), config);
  EXPECT_EQ(near.state(), v1::EPISODE_STATE_SUCCEEDED);
  ASSERT_GE(near.stops_size(), 1);
  EXPECT_EQ(near.stops(0).waypoint_id(), "w2");
  EXPECT_TRUE(near.stops(0).found());
  auto closest_to_rake = [&] {
    double closest = 1e9;
    for (const geometry::Vec3& c : perception_->cameras)
      closest = std::min(closest, std::hypot(c.x - 12.0, c.y));
    return closest;
  };
  // The hand is 0.2 m in front of the body's centre, which stops scan_within_m from the rake.
  EXPECT_NEAR(closest_to_rake(), config.search.looks.within_m - 0.2, 0.01);

  // Looking from the waypoint: every frame from within the hand's reach there, the target unseen.
  perception_->cameras.clear();
  config.search.looks.within_m = 0;
  const v1::Episode from_waypoint = Run(Request(), config);
  EXPECT_EQ(from_waypoint.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_GT(closest_to_rake(), 2.0 - 0.7);  // the hand within 0.7 m of the waypoint
}

TEST_F(EpisodeRunnerTest, LooksWithTheHandToEitherSideSeeWhatTheObjectHidesFromTheWaypoint) {
  perception_->target_waypoint = "w1";  // right behind the hammer, seen from the waypoint's line
  perception_->hidden_on_line = true;
  EpisodeConfig config = AsScored();
  config.found_prior_weight = 0;
  config.search.side_views = search::SideViews::kNever;
  const v1::Episode e = Run(Request(), config);
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  ASSERT_GE(e.stops_size(), 1);
  EXPECT_EQ(e.stops(0).waypoint_id(), "w1");
  EXPECT_TRUE(e.stops(0).found());
  // Seen about as close as a second look would be, the candidate is looked at again from where
  // the robot stands: with the hand at its usual place the hammer is in the way; the first view
  // taken again, the hand where it was, confirms it.
  config.confirmation.enabled = true;
  config.confirmation.min_view_change_m = 1.0;
  const v1::Episode confirmed = Run(Request(), config);
  EXPECT_EQ(confirmed.state(), v1::EPISODE_STATE_SUCCEEDED)
      << confirmed.events(confirmed.events_size() - 1).message();
  EXPECT_EQ(confirmed.unconfirmed_finds(), 0);
  config.confirmation.enabled = false;
  // Without them the first visit sees nothing, and no side view comes.
  config.search.looks.parallax_m = 0;
  const v1::Episode blind = Run(Request(), config);
  EXPECT_EQ(blind.state(), v1::EPISODE_STATE_NOT_FOUND);
}

TEST_F(EpisodeRunnerTest, FacingEachObjectTheViewsDoNotDependOnTheWayTheRobotArrived) {
  perception_->target_waypoint = "w1";
  perception_->seen_right_of_line_m = 0.4;  // only the view with the hand to the right shows it
  // At right angles to the line of sight to the hammer: the hand, ahead of the body, stands 0.19 m
  // left of that line, and the view 0.5 m to its right is 0.31 m right of it.
  robot_->arrival_yaw = M_PI / 2;
  EpisodeConfig config = AsScored();
  config.found_prior_weight = 0;
  config.search.side_views = search::SideViews::kNever;
  const v1::Episode unturned = Run(Request(), config);
  ASSERT_GE(unturned.stops_size(), 1);
  EXPECT_EQ(unturned.stops(0).waypoint_id(), "w1");
  EXPECT_FALSE(unturned.stops(0).found());
  robot_->hands.clear();
  perception_->cameras.clear();
  config.search.looks.face_objects = true;
  const v1::Episode e = Run(Request(), config);
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED);
  ASSERT_GE(e.stops_size(), 1);
  EXPECT_EQ(e.stops(0).waypoint_id(), "w1");
  EXPECT_TRUE(e.stops(0).found());
  // Turned to face the hammer before its views: the hand never behind the shoulder.
  for (const geometry::Se3& hand : robot_->hands) {
    const geometry::Vec3 at = hand.Apply({0, 0, 0});
    EXPECT_GE(at.x, -1e-9) << "hand at " << at.x << ", " << at.y << " in the body";
  }
}

TEST_F(EpisodeRunnerTest, ACancelledEpisodeStopsBeforeTheNextStop) {
  cancelled_ = true;
  const v1::Episode e = Run(Request());
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_CANCELLED);
  EXPECT_EQ(e.stops_size(), 0);
  EXPECT_EQ(states_.back(), v1::EPISODE_STATE_CANCELLED);
}

TEST(EpisodeConfigTest, Validates) {
  EpisodeConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.approach_standoff_m = 0.6;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.search.stop_mass = 0;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.search.looks.within_m = -1;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.search.looks.parallax_m = 0.8;
  EXPECT_FALSE(config.Validate().ok());
}

}  // namespace
}  // namespace losae::orchestrator
