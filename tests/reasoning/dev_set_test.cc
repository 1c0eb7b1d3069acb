// The development set is what the offline scorer's weights are chosen on: it must stay apart from
// every trial, and the chosen defaults must keep what they reached on it.
#include "services/reasoning/tools/dev_set.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "common/world/world.h"
#include "gtest/gtest.h"
#include "services/reasoning/core/offline_scorer.h"
#include "services/reasoning/tools/dev_layouts.h"

namespace losae::reasoning {
namespace {

const std::string kDevSet =
    std::string(LOSAE_SOURCE_DIR) + "/services/reasoning/testing/dev_pairs.json";

TEST(DevSetTest, HoldsAtLeast100PairsAndNoTrialTarget) {
  absl::StatusOr<std::vector<DevFarm>> dev = LoadDevSet(kDevSet);
  ASSERT_TRUE(dev.ok()) << dev.status();
  std::set<std::string> trial_targets;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(
           std::string(LOSAE_SOURCE_DIR) + "/tools/worlds")) {
    if (entry.path().extension() != ".json") continue;
    absl::StatusOr<world::World> w = world::LoadWorldFile(entry.path().string());
    ASSERT_TRUE(w.ok()) << entry.path() << ": " << w.status();
    for (const world::Trial& t : w->trials) trial_targets.insert(t.target);
  }
  ASSERT_GT(trial_targets.size(), 20u);
  size_t pairs = 0;
  for (const DevFarm& farm : *dev) {
    for (const DevItem& item : farm.items) {
      ++pairs;
      EXPECT_EQ(trial_targets.count(item.target), 0u)
          << item.target << " (" << farm.name << ") is a trial's target: the trials are held out";
    }
  }
  EXPECT_GE(pairs, 100u);
}

TEST(DevSetTest, DefaultsKeepWhatTheTunerReached) {
  absl::StatusOr<std::vector<DevFarm>> dev = LoadDevSet(kDevSet);
  ASSERT_TRUE(dev.ok()) << dev.status();
  auto scorer = OfflineScorer::Load(DefaultEmbeddingsPath(), "/usr/share/wordnet");
  ASSERT_TRUE(scorer.ok()) << scorer.status();
  absl::StatusOr<RankFigures> figures = EvaluateDevSet(**scorer, *dev);
  ASSERT_TRUE(figures.ok()) << figures.status();
  // losae-tune-offline's choice reached 67 and 87 of 123; the hand-set weights before it, 42
  // and 70.
  EXPECT_GE(figures->top1, 60) << "top-3 " << figures->top3 << " of " << figures->count;
  EXPECT_GE(figures->top3, 80);
}

TEST(DevSetTest, BestRankCountsTiesAgainstTheNearLabel) {
  EXPECT_EQ(BestRank({"a", "b", "c"}, {0.5, 0.3, 0.2}, {"a"}), 1);
  EXPECT_EQ(BestRank({"a", "b", "c"}, {0.4, 0.4, 0.2}, {"a"}), 2);
  EXPECT_EQ(BestRank({"a", "b", "c"}, {0.5, 0.3, 0.2}, {"c", "b"}), 2);
  EXPECT_EQ(BestRank({"a", "b"}, {0.5, 0.5}, {"z"}), 0);
}

TEST(DevSetTest, RefusesANearLabelInNoPlace) {
  const std::string path = ::testing::TempDir() + "/bad_dev.json";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(R"({"farms": [{"name": "x", "places": {"shed": ["hammer"]},
                 "items": [{"target": "nails", "near": ["saw"]}]}]})",
             f);
  std::fclose(f);
  absl::StatusOr<std::vector<DevFarm>> dev = LoadDevSet(path);
  ASSERT_FALSE(dev.ok());
  EXPECT_NE(dev.status().message().find("\"saw\" is in no place"), std::string::npos);
}

TEST(DevLayoutsTest, EveryDevFarmLaysOutAsAValidWorldWithEachTargetAtANearLabel) {
  absl::StatusOr<std::vector<DevFarm>> dev = LoadDevSet(kDevSet);
  ASSERT_TRUE(dev.ok()) << dev.status();
  for (const DevFarm& farm : *dev) {
    for (uint64_t seed : {1, 2}) {
      const world::World w = LayOutDevFarm(farm, seed);
      EXPECT_TRUE(world::ValidateWorld(w).ok()) << farm.name << ": " << world::ValidateWorld(w);
      std::set<std::string> placed;
      std::map<std::string, std::set<std::string>> at;  // stop → labels
      for (const world::Object& o : w.objects) {
        placed.insert(o.label);
        at[o.waypoint].insert(o.label);
      }
      EXPECT_EQ(placed, std::set<std::string>(farm.labels.begin(), farm.labels.end()));
      EXPECT_TRUE(at.count("start") == 0) << "the start holds nothing";
      ASSERT_EQ(w.trials.size(), farm.items.size()) << farm.name;
      for (size_t i = 0; i < w.trials.size(); ++i) {
        const world::Trial& t = w.trials[i];
        EXPECT_EQ(t.target, farm.items[i].target);
        EXPECT_EQ(t.start, "start");
        const std::set<std::string>& there = at[t.target_waypoint];
        EXPECT_TRUE(std::any_of(farm.items[i].near.begin(), farm.items[i].near.end(),
                                [&](const std::string& l) { return there.count(l) > 0; }))
            << farm.name << ": " << t.target << " at " << t.target_waypoint;
      }
    }
    EXPECT_EQ(world::WorldToJson(LayOutDevFarm(farm, 7)), world::WorldToJson(LayOutDevFarm(farm, 7)));
    EXPECT_NE(world::WorldToJson(LayOutDevFarm(farm, 7)), world::WorldToJson(LayOutDevFarm(farm, 8)));
  }
}

TEST(DevLayoutsTest, PlacesStandApartAndTheirStopsTogether) {
  DevFarm farm{"two sheds", {"drill", "hammer", "nails", "rake", "saw"},
               {{"hammer", "nails", "saw", "drill"}, {"rake"}}, {{"screws", {"nails"}}}};
  const world::World w = LayOutDevFarm(farm, 3, {.labels_per_stop = 2});
  ASSERT_EQ(w.waypoints.size(), 4u);  // start, the workshop's two stops, the rake's one
  auto position = [&](const std::string& id) {
    for (const world::Waypoint& p : w.waypoints) {
      if (p.id == id) return std::make_pair(p.x, p.y);
    }
    ADD_FAILURE() << "no stop " << id;
    return std::make_pair(0.0, 0.0);
  };
  auto gap = [&](const std::string& a, const std::string& b) {
    return std::hypot(position(a).first - position(b).first, position(a).second - position(b).second);
  };
  EXPECT_NEAR(gap("p0s0", "p0s1"), 5.0, 1e-9);  // opposite sides of a 2.5 m circle
  EXPECT_GT(gap("p0s0", "p1s0"), 9.0 - 2.5 - 1e-9);
  EXPECT_GT(gap("start", "p1s0"), 9.0 - 1e-9);
  EXPECT_EQ(w.edges.size(), 6u);  // every two stops
}

}  // namespace
}  // namespace losae::reasoning
