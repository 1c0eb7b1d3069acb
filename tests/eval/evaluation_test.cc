// The harness on a hand-built farm where path efficiency is worked out by hand, its determinism,
// and its refusal of a broken world before any episode runs.
#include "tools/eval/evaluation.h"

#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/subprocess.h"

namespace losae::eval {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// S(0,0) — A(2,0) — B(4,0), S — C(0,3). A hammer at A, a bucket at B, a hose at C; the nails are at
// B.
world::World HandWorld() {
  absl::StatusOr<world::World> w = world::ParseWorld(R"({
    "name": "hand",
    "waypoints": [{"id": "S", "x": 0, "y": 0}, {"id": "A", "x": 2, "y": 0},
                  {"id": "B", "x": 4, "y": 0}, {"id": "C", "x": 0, "y": 3}],
    "edges": [{"from": "S", "to": "A"}, {"from": "A", "to": "B"}, {"from": "S", "to": "C"}],
    "objects": [{"label": "hammer", "waypoint": "A", "x": 2, "y": 1, "z": 0},
                {"label": "bucket", "waypoint": "B", "x": 4, "y": 1, "z": 0},
                {"label": "hose", "waypoint": "C", "x": 0, "y": 4, "z": 0}],
    "trials": [{"target": "nails", "target_waypoint": "B", "target_xyz": [4.2, 0.5, 0], "start": "S"}]
  })");
  EXPECT_TRUE(w.ok()) << w.status();
  return *w;
}

Method Named(const std::string& name) {
  absl::StatusOr<std::vector<Method>> methods = ParseMethods(name);
  EXPECT_TRUE(methods.ok()) << methods.status();
  return methods->at(0);
}

Reasoner Fixed(std::map<std::string, double> scores) {
  Reasoner r;
  r.score_objects = [scores](const std::string&, const std::vector<std::string>&,
                             const std::vector<std::vector<std::string>>&) {
    return absl::StatusOr<std::map<std::string, double>>(scores);
  };
  r.score_rooms = r.score_objects;
  r.similarity = r.score_objects;
  return r;
}

TEST(EvaluationTest, PathEfficiencyMatchesTheHandComputation) {
  const world::World w = HandWorld();
  // p: hose 0.5, hammer 0.3, bucket 0.2. Hottest object: C (3 m), A (3 + 2 = 8 m), B (10 m): found
  // at B after 10 m; the shortest path S→B is 4 m, so PE = SPL = 0.4 after 3 stops.
  Reasoner r = Fixed({{"hose", 0.5}, {"hammer", 0.3}, {"bucket", 0.2}});
  absl::StatusOr<EpisodeResult> e = RunOfflineEpisode(w, 0, "S", Named("hottest_object"), r, {});
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_TRUE(e->found);
  EXPECT_DOUBLE_EQ(e->shortest_m, 4.0);
  EXPECT_DOUBLE_EQ(e->distance_m, 10.0);
  EXPECT_DOUBLE_EQ(e->pe, 0.4);
  EXPECT_DOUBLE_EQ(e->spl, 0.4);
  EXPECT_EQ(e->stops_visited, 3);
  // Expected distance: C,A,B costs 0.5·3 + 0.3·8 + 0.2·10 = 5.9, the least of the orders: the same.
  EXPECT_DOUBLE_EQ(RunOfflineEpisode(w, 0, "S", Named("expected_distance"), r, {})->pe, 0.4);
  // Giving up at 0.75: C and A hold 0.8 before B is reached — not found, PE 0.
  OfflineOptions early;
  early.spec.stop_mass = 0.75;
  early.spec.side_views = search::SideViews::kNever;
  absl::StatusOr<EpisodeResult> gave_up =
      RunOfflineEpisode(w, 0, "S", Named("hottest_object"), r, early);
  EXPECT_FALSE(gave_up->found);
  EXPECT_DOUBLE_EQ(gave_up->pe, 0.0);
  EXPECT_EQ(gave_up->stops_visited, 2);
  // With the orchestrator's second pass, C and A are searched again from beside their objects
  // (the hottest first: back to C, then A) before the search ends.
  early.spec.side_views = search::SideViews::kSecondPass;
  absl::StatusOr<EpisodeResult> second =
      RunOfflineEpisode(w, 0, "S", Named("hottest_object"), r, early);
  EXPECT_FALSE(second->found);
  EXPECT_EQ(second->stops_visited, 4);
  EXPECT_DOUBLE_EQ(second->distance_m, 3 + 5 + 5 + 5);
  EXPECT_EQ(second->first_plan, (std::vector<std::string>{"C", "A", "B"}));
  // The bucket most likely: straight to B, PE 1.
  Reasoner right = Fixed({{"hose", 0.1}, {"hammer", 0.2}, {"bucket", 0.7}});
  EXPECT_DOUBLE_EQ(RunOfflineEpisode(w, 0, "S", Named("hottest_object"), right, {})->pe, 1.0);
  // Starting on the target's waypoint: eq. 3 searches it first, at no distance — PE 1; the hottest
  // object walks away to the hose first, and any walk from a start of p_s = 0 has PE 0.
  EXPECT_DOUBLE_EQ(RunOfflineEpisode(w, 0, "B", Named("losae"), r, {})->pe, 1.0);
  EXPECT_DOUBLE_EQ(RunOfflineEpisode(w, 0, "B", Named("hottest_object"), r, {})->pe, 0.0);
  // The references: the oracle walks straight to B whatever reasoning says; uniform plans the
  // default search with every stop equally likely (A and B on the way out before C).
  EXPECT_DOUBLE_EQ(RunOfflineEpisode(w, 0, "S", Named("oracle"), r, {})->pe, 1.0);
  absl::StatusOr<EpisodeResult> uniform = RunOfflineEpisode(w, 0, "S", Named("uniform"), r, {});
  EXPECT_EQ(uniform->first_plan, (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_DOUBLE_EQ(uniform->pe, 1.0);
  // A detector that always misses never finds it.
  OfflineOptions blind;
  blind.miss_rate = 0.999999;
  const absl::StatusOr<EpisodeResult> missed = RunOfflineEpisode(w, 0, "S", Named("losae"), r, blind);
  ASSERT_TRUE(missed.ok()) << missed.status();
  EXPECT_FALSE(missed->found);
  // Every place was visited and looked at: NOT_FOUND by the orchestrator's rule, not FAILED.
  EXPECT_FALSE(missed->failed);
}

TEST(EvaluationTest, SummariesAndMethods) {
  std::vector<EpisodeResult> episodes = {{"w", 0, "S", "n", "losae", true, 10, 4, 0.4, 0.4, 3},
                                         {"w", 0, "A", "n", "losae", false, 8, 2, 0, 0, 2}};
  const auto s = Summarize(episodes, {Named("losae")});
  EXPECT_EQ(s.at("losae").episodes, 2);
  EXPECT_DOUBLE_EQ(s.at("losae").sr, 0.5);
  EXPECT_DOUBLE_EQ(s.at("losae").pe_mean, 0.2);
  EXPECT_NEAR(s.at("losae").pe_std, std::sqrt(0.08), 1e-12);
  EXPECT_DOUBLE_EQ(s.at("losae").mean_stops, 2.5);
  EXPECT_DOUBLE_EQ(s.at("losae").refresh_mean_m, -1) << "no refresh between episodes";
  // Under churn with a refresh after each episode: the memory after the sequence (the farm's
  // last episode) and over it, and the refreshes' mean walk.
  for (auto [e, precision, recall, refresh] :
       {std::tuple{&episodes[0], 0.8, 0.6, 100.0}, std::tuple{&episodes[1], 1.0, 0.9, 50.0}}) {
    e->memory_precision = precision;
    e->memory_recall = recall;
    e->refresh_m = refresh;
  }
  const MethodSummary churned = Summarize(episodes, {Named("losae")}).at("losae");
  EXPECT_DOUBLE_EQ(churned.refresh_mean_m, 75);
  EXPECT_DOUBLE_EQ(churned.memory_precision, 1.0);
  EXPECT_DOUBLE_EQ(churned.memory_recall_mean, 0.75);
  EXPECT_EQ(ParseMethods("losae,expected_distance+replan")->at(1).name(),
            "expected_distance+replan");
  EXPECT_FALSE(ParseMethods("losae,astar").ok());
  EXPECT_EQ(ParseMethods("default")->at(0).objective, "expected_time");
  EXPECT_EQ(ParseMethods("uniform")->at(0).belief, Belief::kUniform);
  EXPECT_EQ(ParseMethods("oracle+replan")->at(0).belief, Belief::kOracle);
  EXPECT_FALSE(ParseMethods("").ok());
}

TEST(EvaluationTest, CalibrationMatchesTheHandComputation) {
  // Two episodes: a belief of 0.7 / 0.3 with the target at the 0.7 waypoint, and one of 0.8 / 0.2
  // with the target where it believed 0.2.
  EpisodeResult right{"w", 0, "S", "nails", "default"}, wrong{"w", 1, "S", "nails", "default"};
  right.belief = {{"a", 0.7}, {"b", 0.3}};
  right.true_waypoint = "a";
  wrong.belief = {{"a", 0.8}, {"b", 0.2}};
  wrong.true_waypoint = "b";
  EpisodeResult silent{"w", 2, "S", "nails", "default"};  // said nothing: left out
  const Calibration c = CalibrationOf({&right, &wrong, &silent});
  EXPECT_EQ(c.episodes, 2);
  EXPECT_NEAR(c.true_stop_mass, (0.7 + 0.2) / 2, 1e-12);
  EXPECT_NEAR(c.true_stop_rank, (1 + 2) / 2.0, 1e-12);
  // Brier: (0.3² + 0.3²) and (0.8² + 0.8²), averaged.
  EXPECT_NEAR(c.brier, (0.18 + 1.28) / 2, 1e-12);
  // Bins of 0.1: 0.2 → hit, 0.3 → miss, 0.7 → hit, 0.8 → miss; each bin one forecast:
  // |0.2 − 1| + |0.3 − 0| + |0.7 − 1| + |0.8 − 0|, over 4.
  EXPECT_NEAR(c.ece, (0.8 + 0.3 + 0.3 + 0.8) / 4, 1e-12);
  EXPECT_EQ(c.bins[7].count, 1);
  EXPECT_DOUBLE_EQ(c.bins[7].hit_rate, 1.0);
  // The target where the belief put nothing: mass 0, ranked after both, and a hit in bin 0.
  EpisodeResult moved{"w", 3, "S", "nails", "default"};
  moved.belief = {{"a", 0.5}, {"b", 0.5}};
  moved.true_waypoint = "c";
  const Calibration m = CalibrationOf({&moved});
  EXPECT_DOUBLE_EQ(m.true_stop_mass, 0.0);
  EXPECT_DOUBLE_EQ(m.true_stop_rank, 3.0);
  EXPECT_EQ(m.bins[0].count, 1);
  EXPECT_NEAR(m.brier, 0.25 + 0.25 + 1.0, 1e-12);
  // In the summary, results.json and the report.
  Outputs o;
  o.mode = "offline";
  o.methods = {Named("default")};
  o.episodes = {right, wrong};
  EXPECT_NEAR(Summarize(o.episodes, o.methods).at("default").calibration.ece, 0.55, 1e-12);
  EXPECT_THAT(ResultsJson(o), HasSubstr("\"calibration_ece\": 0.55"));
  EXPECT_THAT(ResultsJson(o), HasSubstr("\"true_stop_rank\": 1.5"));
  // The likeliest waypoint: 0.7 (right) and 0.8 (wrong).
  EXPECT_NEAR(c.top1_confidence, 0.75, 1e-12);
  EXPECT_NEAR(c.top1_accuracy, 0.5, 1e-12);
  EXPECT_THAT(ReportMarkdown(o),
              HasSubstr("| default | 2 | 0.450 | 1.50 | 0.730 | 0.550 | 0.750 | 0.500 |"));
}

// --learn-online's curve: per block of a farm's episodes, the mass the belief used put on the true
// waypoint beside what the global calibration alone would have put there.
TEST(EvaluationTest, TheLearningCurveSetsWhatWasLearnedBesideTheGlobalCalibration) {
  std::vector<EpisodeResult> episodes;
  for (int i = 0; i < 4; ++i) {
    EpisodeResult e{"farm", i, "S", "nails", "default"};
    e.found = i != 3;
    e.raw_belief = {{"hammer", "a", 0.6}, {"bucket", "b", 0.4}};
    e.true_waypoint = "a";
    e.calibration_episodes = i >= 2 ? 2 : 0;
    // The first two used the global calibration (the identity here), the others a sharper one.
    e.belief = i >= 2 ? std::map<std::string, double>{{"a", 0.9}, {"b", 0.1}}
                      : std::map<std::string, double>{{"a", 0.6}, {"b", 0.4}};
    episodes.push_back(e);
  }
  EXPECT_EQ(CalibrationSamplesOf(episodes, "default").size(), 3u) << "found episodes only";
  EXPECT_TRUE(CalibrationSamplesOf(episodes, "uniform").empty());
  const std::vector<LearningPoint> curve = LearningCurve(episodes, "default", {}, 2);
  ASSERT_EQ(curve.size(), 2u);
  EXPECT_EQ(curve[0].first_index, 0);
  EXPECT_EQ(curve[1].last_index, 3);
  EXPECT_NEAR(curve[0].used_mass, 0.6, 1e-12);
  EXPECT_NEAR(curve[1].used_mass, 0.9, 1e-12);
  EXPECT_NEAR(curve[1].global_mass, 0.6, 1e-12);
  EXPECT_EQ(curve[1].learned, 2);
  Outputs o;
  o.mode = "offline";
  o.methods = {Named("default")};
  o.episodes = episodes;
  o.learning_curve = curve;
  EXPECT_THAT(ResultsJson(o), HasSubstr("\"learn_online\""));
  EXPECT_THAT(ReportMarkdown(o), HasSubstr("| 3–4 | 2 | 0.900 | 0.600 | 2 |"));
}

TEST(EvaluationTest, MovedNeighboursCarryTheTargetToAnotherWaypoint) {
  absl::StatusOr<world::World> campus =
      world::LoadWorldFile(LOSAE_SOURCE_DIR "/tools/worlds/campus_farm.json");
  ASSERT_TRUE(campus.ok());
  world::World moved = *campus;
  const std::vector<std::optional<NeighbourMove>> moves = MoveNeighbours(&moved, 5);
  ASSERT_EQ(moves.size(), campus->trials.size());
  EXPECT_EQ(moved.objects.size(), campus->objects.size()) << "the memory stays as explored";
  int carried = 0;
  for (size_t t = 0; t < moves.size(); ++t) {
    if (!moves[t].has_value()) continue;
    ++carried;
    const world::Trial &before = campus->trials[t], &after = moved.trials[t];
    EXPECT_EQ(moves[t]->from_waypoint, before.target_waypoint);
    EXPECT_NE(after.target_waypoint, before.target_waypoint);
    EXPECT_EQ(after.target_waypoint, moves[t]->to_waypoint);
    // The target keeps its place beside the object.
    const world::Object* neighbour = nullptr;
    for (const world::Object& o : campus->objects)
      if (o.label == moves[t]->label && o.waypoint == before.target_waypoint) neighbour = &o;
    ASSERT_NE(neighbour, nullptr);
    EXPECT_NEAR(after.target_xyz[0] - moves[t]->object_xyz[0], before.target_xyz[0] - neighbour->x,
                1e-9);
    EXPECT_NEAR(after.target_xyz[1] - moves[t]->object_xyz[1], before.target_xyz[1] - neighbour->y,
                1e-9);
  }
  EXPECT_GT(carried, 0);
  world::World again = *campus;
  EXPECT_EQ(MoveNeighbours(&again, 5)[0]->to_waypoint, moves[0]->to_waypoint) << "seeded";
}

// --churn: each day changes about the fraction asked for, never a target or a label the farm
// holds twice (the simulator removes by label), seeded; the farm's objects follow the changes.
TEST(EvaluationTest, ChurnChangesASeededShareOfTheFarmAndTheFarmFollows) {
  absl::StatusOr<world::World> campus =
      world::LoadWorldFile(LOSAE_SOURCE_DIR "/tools/worlds/campus_farm.json");
  ASSERT_TRUE(campus.ok());
  std::map<std::string, int> count;
  for (const world::Object& o : campus->objects) ++count[o.label];
  std::vector<world::Object> farm = campus->objects, removed;
  int changes = 0, moves = 0, removes = 0, adds = 0;
  for (int day = 0; day < 20; ++day) {
    const std::vector<ChurnOp> ops = ChurnFarm(*campus, &farm, &removed, 0.1, 7, day);
    changes += static_cast<int>(ops.size());
    for (const ChurnOp& op : ops) {
      EXPECT_EQ(count[op.label], 1) << op.label;
      if (op.kind == ChurnOp::Kind::kRemove) {
        for (size_t t = 0; t < campus->trials.size(); ++t)
          EXPECT_NE(op.label, TrialNeighbour(*campus, static_cast<int>(t))) << "moved, not taken";
      }
      for (const world::Trial& t : campus->trials) EXPECT_NE(op.label, t.target);
      if (op.kind == ChurnOp::Kind::kRemove) {
        ++removes;
        continue;
      }
      op.kind == ChurnOp::Kind::kMove ? ++moves : ++adds;
      // Where the farm now has it.
      bool there = false;
      for (const world::Object& o : farm)
        there |= o.label == op.label && o.x == op.xyz[0] && o.y == op.xyz[1] && o.waypoint == op.waypoint;
      EXPECT_TRUE(there) << op.label;
    }
  }
  EXPECT_EQ(farm.size() + removed.size(), campus->objects.size());
  // About a tenth of the farm a day.
  EXPECT_NEAR(changes / 20.0, 0.1 * campus->objects.size(), 0.5 * 0.1 * campus->objects.size());
  EXPECT_GT(moves, 0);
  EXPECT_GT(removes, 0);
  EXPECT_GT(adds, 0);
  std::vector<world::Object> again = campus->objects, again_removed;
  const std::vector<ChurnOp> first = ChurnFarm(*campus, &again, &again_removed, 0.1, 7, 0);
  std::vector<world::Object> other = campus->objects, other_removed;
  const std::vector<ChurnOp> same = ChurnFarm(*campus, &other, &other_removed, 0.1, 7, 0);
  ASSERT_EQ(first.size(), same.size());
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first[0].label, same[0].label) << "seeded";
  EXPECT_TRUE(ChurnFarm(*campus, &other, &other_removed, 0, 7, 1).empty());
}

TEST(EvaluationTest, UnderChurnATargetLiesByItsNeighbourWhereverThatNowStands) {
  const world::World w = HandWorld();
  ASSERT_FALSE(w.trials.empty());
  const world::Trial& trial = w.trials[0];
  // Its neighbour: the nearest object at its waypoint.
  const world::Object* neighbour = nullptr;
  for (const world::Object& o : w.objects) {
    if (o.waypoint == trial.target_waypoint &&
        (neighbour == nullptr ||
         std::hypot(o.x - trial.target_xyz[0], o.y - trial.target_xyz[1]) <
             std::hypot(neighbour->x - trial.target_xyz[0], neighbour->y - trial.target_xyz[1])))
      neighbour = &o;
  }
  ASSERT_NE(neighbour, nullptr);
  std::vector<world::Object> farm = w.objects;
  EXPECT_EQ(TrialOnChurnedFarm(w, 0, farm).target_xyz, trial.target_xyz) << "nothing moved";
  for (world::Object& o : farm) {
    if (o.label == neighbour->label) {
      o.x += 10;
      o.y -= 2;
      o.waypoint = "elsewhere";
    }
  }
  const world::Trial moved = TrialOnChurnedFarm(w, 0, farm);
  EXPECT_NEAR(moved.target_xyz[0], trial.target_xyz[0] + 10, 1e-9);
  EXPECT_NEAR(moved.target_xyz[1], trial.target_xyz[1] - 2, 1e-9);
  EXPECT_EQ(moved.target_waypoint, "elsewhere");
  std::vector<world::Object> taken;
  for (const world::Object& o : w.objects)
    if (o.label != neighbour->label) taken.push_back(o);
  EXPECT_EQ(TrialOnChurnedFarm(w, 0, taken).target_waypoint, trial.target_waypoint) << "left there";
  // Carried next to a waypoint, the target would lie under a robot standing there: the other side.
  for (world::Object& o : farm) {
    if (o.label == neighbour->label) {
      o.x = 2 - (trial.target_xyz[0] - neighbour->x);  // the target would land on waypoint A (2, 0)
      o.y = 0 - (trial.target_xyz[1] - neighbour->y);
      o.waypoint = "A";
    }
  }
  const world::Trial beside = TrialOnChurnedFarm(w, 0, farm);
  EXPECT_GT(std::hypot(beside.target_xyz[0] - 2, beside.target_xyz[1]), 0.6);
}

TEST(EvaluationTest, ANeighbourIsRememberedOnlyWhereItStandsToday) {
  const world::World w = HandWorld();
  ASSERT_FALSE(w.trials.empty());
  const std::string label = TrialNeighbour(w, 0);
  ASSERT_FALSE(label.empty());
  std::vector<world::Object> farm = w.objects;
  EXPECT_EQ(NeighbourRemembered(w, 0, farm, w.objects), true) << "as explored";
  world::Object* neighbour = nullptr;
  for (world::Object& o : farm)
    if (o.label == label) neighbour = &o;
  ASSERT_NE(neighbour, nullptr);
  neighbour->x += 5;  // carried off: the memory of the exploration holds its old place
  EXPECT_EQ(NeighbourRemembered(w, 0, farm, w.objects), false);
  std::vector<world::Object> seen_since = w.objects;
  for (world::Object& o : seen_since)
    if (o.label == label) o.x += 5.3;  // a look saw it there: 0.3 m off is the same place
  EXPECT_EQ(NeighbourRemembered(w, 0, farm, seen_since), true);
  farm.push_back(*neighbour);  // two of its label: which one the target sits by is not known
  EXPECT_EQ(NeighbourRemembered(w, 0, farm, seen_since), std::nullopt);
}

TEST(EvaluationTest, MemoryScoreCountsWhatIsRightBothWays) {
  const std::vector<world::Object> farm = {{"hammer", "a", 0, 0, 0, std::nullopt},
                                           {"hose", "b", 3, 3, 0, std::nullopt},
                                           {"rake", "b", 6, 3, 0, std::nullopt}};
  // The hammer right, the hose where it was before it moved, a bucket gone from the farm.
  const std::vector<world::Object> remembered = {{"hammer", "a", 0.2, 0.1, 0, std::nullopt},
                                                 {"hose", "a", 9, 9, 0, std::nullopt},
                                                 {"bucket", "a", 1, 1, 0, std::nullopt},
                                                 {"rake", "b", 6.3, 3.3, 0, std::nullopt}};
  const MemoryScore score = ScoreMemory(farm, remembered);
  EXPECT_DOUBLE_EQ(score.precision, 2.0 / 4);  // the rake is 0.42 m off: within 0.5 m
  EXPECT_DOUBLE_EQ(score.recall, 2.0 / 3);
  EXPECT_THAT(score.wrong, ::testing::ElementsAre("hose@a (9.00, 9.00)", "bucket@a (1.00, 1.00)"));
  EXPECT_THAT(score.missed, ::testing::ElementsAre("hose@b (3.00, 3.00)"));
  EXPECT_DOUBLE_EQ(ScoreMemory(farm, {}).precision, -1);
  EXPECT_DOUBLE_EQ(ScoreMemory(farm, {}).recall, 0);
}

TEST(EvaluationTest, MemoryAccuracyMatchesEachPlacedObjectToItsNearestNamesake) {
  const std::vector<world::Object> placed = {{"hammer", "a", 0, 0, 0, std::nullopt},
                                             {"hammer", "b", 10, 0, 0, std::nullopt},
                                             {"shovel", "a", 0, 5, 0, std::nullopt},
                                             {"hose", "b", 3, 3, 0, std::nullopt}};
  const std::vector<world::Object> remembered = {{"hammer", "a", 0.1, 0, 0, std::nullopt},
                                                 {"hammer", "b", 10, 0.3, 0, std::nullopt},
                                                 {"shovel", "a", 0, 5.2, 0, std::nullopt},
                                                 {"hose", "b", 3, 5, 0, std::nullopt}};
  const MemoryAccuracy m = MeasureMemory("farm", placed, remembered);
  EXPECT_EQ(m.placed, 4);
  EXPECT_EQ(m.remembered, 4);
  EXPECT_EQ(m.matched, 3);  // the hose was remembered 2 m off: not matched
  EXPECT_NEAR(m.median_error_m, 0.2, 1e-9);
  EXPECT_NEAR(m.p90_error_m, 0.3, 1e-9);
}

TEST(EvaluationTest, DegradedAnswersAndEpisodesAreReported) {
  Outputs o;
  o.mode = "sim";
  o.backend = "openai";
  o.methods = {Named("default")};
  EpisodeResult a{"farm", 0, "w0", "nails", o.methods[0].name()};
  a.degraded = true;
  EpisodeResult b{"farm", 1, "w0", "bolts", o.methods[0].name()};
  o.episodes = {a, b};
  o.reasoning_answers = 5;
  o.reasoning_degraded = 2;
  o.degraded_example = "openai failed for 1 of 30 labels";
  const std::string json = ResultsJson(o);
  EXPECT_THAT(json, HasSubstr("\"degraded\": 2"));
  EXPECT_THAT(json, HasSubstr("\"degraded_episodes\": 1"));
  const std::string md = ReportMarkdown(o);
  EXPECT_THAT(md,
              HasSubstr("5 of the harness's queries; 2 came back degraded (first: openai failed"));
  EXPECT_THAT(md, HasSubstr("1 of 2 episodes were marked degraded"));
}

TEST(EvaluationTest, TimesLearnedFromAnInstantSimulatorAreFlagged) {
  Outputs o;
  o.mode = "sim";
  o.methods = {Named("default")};
  EpisodeResult first{"farm", 0, "w0", "nails", o.methods[0].name()};
  EpisodeResult learned{"farm", 1, "w0", "bolts", o.methods[0].name()};
  learned.times_learned = true;
  learned.priced_walk_speed_mps = 12.99;
  o.episodes = {first, learned};
  o.sim_time_scale = 0;
  EXPECT_EQ(EpisodesPricedByInstantTimes(o), 1);
  EXPECT_THAT(InstantTimesWarning(o), HasSubstr("1 of 2 episodes were priced by times the "
                                                "orchestrator learned from an instant simulator"));
  EXPECT_THAT(InstantTimesWarning(o), HasSubstr("up to 13.0 m/s"));
  EXPECT_THAT(ReportMarkdown(o), HasSubstr("--learn_times=false"));
  EXPECT_THAT(ResultsJson(o), HasSubstr("\"episodes_priced_by_instant_times\": 1"));
  // A simulator with a clock of its own pace, or the defaults' times, is what the robot would do.
  for (double scale : {0.05, -1.0}) {
    o.sim_time_scale = scale;
    EXPECT_EQ(InstantTimesWarning(o), "") << scale;
    EXPECT_THAT(ReportMarkdown(o), Not(HasSubstr("--learn_times=false"))) << scale;
  }
  o.sim_time_scale = 0;
  o.episodes = {first, first};
  EXPECT_EQ(InstantTimesWarning(o), "");
}

TEST(EvaluationTest, StartsAreSeeded) {
  absl::StatusOr<world::World> campus =
      world::LoadWorldFile(LOSAE_SOURCE_DIR "/tools/worlds/campus_farm.json");
  ASSERT_TRUE(campus.ok());
  const std::vector<std::string> a = TrialStarts(*campus, 0, 10, 7),
                                 b = TrialStarts(*campus, 0, 10, 7),
                                 c = TrialStarts(*campus, 0, 10, 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(a[0], campus->trials[0].start);  // the trial's own start first
  EXPECT_EQ(c[0], campus->trials[0].start);
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(EvalCommandTest, SameSeedSameBytesAndBrokenWorldsRefusedFirst) {
  const std::string dir = ::testing::TempDir() + "/eval-" + std::to_string(getpid());
  auto run = [&](const std::string& out, const std::string& seed) {
    return testing::RunCommand({LOSAE_EVAL, "--world", LOSAE_SOURCE_DIR "/tools/worlds/tiny.json",
                                "--world", LOSAE_SOURCE_DIR "/tools/worlds/campus_farm.json",
                                "--starts-per-trial", "3", "--seed", seed, "--out", out},
                               absl::Seconds(120));
  };
  const testing::CommandResult first = run(dir + "/a", "5");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_THAT(first.output, HasSubstr("Table 2"));
  const testing::CommandResult again = run(dir + "/b", "5");
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_EQ(Read(dir + "/a/results.json"), Read(dir + "/b/results.json"));
  const testing::CommandResult other = run(dir + "/c", "6");
  ASSERT_EQ(other.exit_code, 0);
  EXPECT_NE(Read(dir + "/a/results.json"), Read(dir + "/c/results.json"));
  for (const char* file : {"report.md", "pe.png", "spl.png", "per_trial.png"}) {
    EXPECT_TRUE(std::ifstream(dir + "/a/" + file).good()) << file;
  }
  const std::string json = Read(dir + "/a/results.json");
  for (const char* key : {"\"mode\"", "\"backend\"", "\"worlds\"", "\"methods\"", "\"episodes\"",
                          "\"sr\"", "\"spl\"", "\"pe_mean\"", "\"pe_std\"", "\"mean_distance_m\"",
                          "\"mean_stops\"", "\"shortest_m\"", "\"stops_visited\""}) {
    EXPECT_THAT(json, HasSubstr(key));
  }
  // A world with an edge to nowhere: refused with the foundation's message, nothing run or written.
  const std::string broken = dir + "/broken.json";
  std::string text = Read(LOSAE_SOURCE_DIR "/tools/worlds/tiny.json");
  text.replace(text.find("\"edges\": ["), 10,
               "\"edges\": [{\"from\": \"a\", \"to\": \"nowhere\"}, ");
  std::ofstream(broken) << text;
  const testing::CommandResult refused =
      testing::RunCommand({LOSAE_EVAL, "--world", LOSAE_SOURCE_DIR "/tools/worlds/tiny.json",
                           "--world", broken, "--out", dir + "/d"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.output, HasSubstr("nowhere"));
  EXPECT_THAT(refused.output, ::testing::Not(HasSubstr("episodes (")));
  EXPECT_FALSE(std::ifstream(dir + "/d/results.json").good());
}

}  // namespace
}  // namespace losae::eval
