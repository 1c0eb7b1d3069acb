// The development set is what the offline scorer's weights are chosen on: it must stay apart from
// every trial, and the chosen defaults must keep what they reached on it.
#include "services/reasoning/tools/dev_set.h"

#include <filesystem>
#include <set>

#include "common/world/world.h"
#include "gtest/gtest.h"
#include "services/reasoning/core/offline_scorer.h"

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

}  // namespace
}  // namespace losae::reasoning
