#include "services/reasoning/core/offline_scorer.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "absl/time/clock.h"
#include "common/world/world.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::reasoning {
namespace {

OfflineScorer& Scorer() {
  static OfflineScorer* scorer = [] {
    auto loaded = OfflineScorer::Load(DefaultEmbeddingsPath(), "/usr/share/wordnet");
    EXPECT_TRUE(loaded.ok()) << loaded.status();
    return loaded.ok() ? loaded->release() : nullptr;
  }();
  return *scorer;
}

double P(const ScoreResult& result, const std::string& label) {
  for (const LabelScore& s : result.scores) {
    if (s.label == label) return s.probability;
  }
  return -1;
}

TEST(OfflineScorerTest, DistributionIsNormalisedAndDeterministic) {
  const std::vector<std::string> seen = {"hammer", "water tap", "shovel", "harvest bin"};
  auto first = Scorer().ScoreObjects("nails", seen, absl::InfiniteFuture());
  auto second = Scorer().ScoreObjects("nails", seen, absl::InfiniteFuture());
  ASSERT_TRUE(first.ok()) << first.status();
  double total = 0;
  for (const LabelScore& s : first->scores) total += s.probability;
  EXPECT_NEAR(total, 1.0, 1e-12);
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(first->scores[i].label, seen[i]);
    EXPECT_EQ(first->scores[i].probability, second->scores[i].probability);
  }
  EXPECT_EQ(first->backend, "offline");
}

TEST(OfflineScorerTest, RelatedObjectsScoreHigher) {
  auto nails = Scorer().ScoreObjects("nails", {"hammer", "water tap", "harvest bin"},
                                     absl::InfiniteFuture());
  ASSERT_TRUE(nails.ok());
  EXPECT_GT(P(*nails, "hammer"), P(*nails, "water tap"));
  EXPECT_GT(P(*nails, "hammer"), P(*nails, "harvest bin"));
  auto sprinkler = Scorer().ScoreObjects("sprinkler", {"garden hose", "chisel", "paint can"},
                                         absl::InfiniteFuture());
  ASSERT_TRUE(sprinkler.ok());
  EXPECT_GT(P(*sprinkler, "garden hose"), P(*sprinkler, "chisel"));
}

TEST(OfflineScorerTest, MultiWordLabelsUseHeadAndModifiers) {
  EXPECT_GT(Scorer().EmbeddingSimilarity("water hose nozzle", "garden hose"),
            Scorer().EmbeddingSimilarity("water hose nozzle", "bolt cutters"));
  // A label made only of unknown words has no vector but still gets a probability.
  auto odd = Scorer().ScoreObjects("drill", {"qqxzv wwqpt", "hammer"}, absl::InfiniteFuture());
  ASSERT_TRUE(odd.ok());
  EXPECT_GT(P(*odd, "qqxzv wwqpt"), 0);
  EXPECT_GT(P(*odd, "hammer"), P(*odd, "qqxzv wwqpt"));
}

TEST(OfflineScorerTest, RoomsAndSimilarity) {
  auto rooms = Scorer().ScoreRooms("screwdriver", {"tool storage", "wash station"},
                                   absl::InfiniteFuture());
  ASSERT_TRUE(rooms.ok());
  EXPECT_NEAR(P(*rooms, "tool storage") + P(*rooms, "wash station"), 1.0, 1e-12);
  auto similarity =
      Scorer().Similarity("drill", {"screwdriver", "colander"}, absl::InfiniteFuture());
  ASSERT_TRUE(similarity.ok());
  EXPECT_GT(similarity->similarities[0].similarity, similarity->similarities[1].similarity);
}

TEST(NormalizeScoresTest, ExponentiatesAndNormalisesSkippingErrors) {
  std::vector<LabelScore> scores(3);
  scores[0].mean_logprob = std::log(0.2);
  scores[1].mean_logprob = std::log(0.6);
  scores[2].error = "missing logprobs";
  ASSERT_TRUE(NormalizeScores(scores).ok());
  EXPECT_NEAR(scores[0].probability, 0.25, 1e-12);
  EXPECT_NEAR(scores[1].probability, 0.75, 1e-12);
  EXPECT_EQ(scores[2].probability, 0);
  std::vector<LabelScore> all_bad(1);
  all_bad[0].error = "timeout";
  EXPECT_EQ(NormalizeScores(all_bad).code(), absl::StatusCode::kUnavailable);
}

}  // namespace
}  // namespace losae::reasoning
