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
  auto rooms =
      Scorer().ScoreRooms("screwdriver", {"tool storage", "wash station"}, absl::InfiniteFuture());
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

TEST(OfflineScorerTest, DefinitionsAndSharedWordsCount) {
  // WordNet: "nail: a thin pointed piece of metal that is hammered into materials ...".
  EXPECT_GT(Scorer().Parts("nails", "hammer").definition, 0.5);
  EXPECT_EQ(Scorer().Parts("nails", "water tap").definition, 0);
  EXPECT_GT(Scorer().Parts("compost thermometer", "compost bin").lexical, 0.4);
  EXPECT_GT(Scorer().Parts("chain oil", "chainsaw").lexical, 0.3);  // "chain" begins "chainsaw"
  EXPECT_EQ(Scorer().Parts("chain oil", "water tap").lexical, 0);
  // Stems keep short words apart ("tape" is not "tap", "cane" not "can") and plurals together.
  EXPECT_EQ(Scorer().Parts("tape measure", "water tap").lexical, 0);
  EXPECT_EQ(Scorer().Parts("walking cane", "oil can").lexical, 0);
  EXPECT_GT(Scorer().Parts("boxes", "tool box").same_head, 0.4);
  EXPECT_GT(Scorer().Parts("spare tires", "tire").same_head, 0.4);
  EXPECT_GT(Scorer().Parts("bench brushes", "brush").same_head, 0.4);
}

TEST(OfflineScorerTest, ASharedHeadNounIsItsOwnEvidenceApartFromSharedWords) {
  // "thermometer" is what a "compost thermometer" is, not what it is for.
  const RelatednessParts kind = Scorer().Parts("compost thermometer", "thermometer");
  EXPECT_EQ(kind.lexical, 0);
  EXPECT_EQ(kind.same_head, 1);
  const RelatednessParts purpose = Scorer().Parts("compost thermometer", "compost bin");
  EXPECT_EQ(purpose.lexical, 0.5);
  EXPECT_EQ(purpose.same_head, 0);
  // A head noun that is the other's modifier is a shared word ("packing tape" by the dispenser).
  const RelatednessParts modifier = Scorer().Parts("packing tape", "tape dispenser");
  EXPECT_EQ(modifier.lexical, 0.5);
  EXPECT_EQ(modifier.same_head, 0);
  // Both: the same thing, with a word of its purpose.
  const RelatednessParts both = Scorer().Parts("feed bag", "feed bag");
  EXPECT_EQ(both.lexical + both.same_head, 1);
}

TEST(OfflineScorerTest, APlaceLiftsTheLabelsRememberedTogether) {
  const std::vector<std::string> seen = {"hammer", "vise", "water tap", "garden hose"};
  auto alone = Scorer().ScoreObjects("nails", seen, absl::InfiniteFuture());
  auto placed = Scorer().ScoreObjectsInPlaces(
      "nails", seen, {{"hammer", "vise", "saw"}, {"water tap", "garden hose"}, {"vise"}},
      absl::InfiniteFuture());
  ASSERT_TRUE(alone.ok() && placed.ok());
  // The vise shares the hammer's place: it gains relative to the water things.
  EXPECT_GT(P(*placed, "vise") / P(*placed, "water tap"),
            P(*alone, "vise") / P(*alone, "water tap"));
  double total = 0;
  for (const LabelScore& s : placed->scores) total += s.probability;
  EXPECT_NEAR(total, 1.0, 1e-12);
  // A place of labels the request does not ask about changes nothing.
  auto unrelated =
      Scorer().ScoreObjectsInPlaces("nails", seen, {{"hammer", "saw"}}, absl::InfiniteFuture());
  ASSERT_TRUE(unrelated.ok());
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_DOUBLE_EQ(unrelated->scores[i].probability, alone->scores[i].probability);
  }
}

TEST(CombinedScoresTest, WeighsPartsHubsAndPlacesAsDocumented) {
  OfflineScorerConfig config;
  config.embedding_weight = 1;
  config.taxonomy_weight = config.gloss_weight = config.lexical_weight = 0;
  config.same_head_weight = config.domain_weight = 0;
  config.definition_weight = 2;
  config.part_weight = 0;
  config.hubness_weight = 0;
  config.place_weight = 0.5;
  config.temperature = 0.5;
  std::vector<RelatednessParts> to_target(3);
  to_target[0].embedding = 0.2;
  to_target[1].embedding = 0.1;
  to_target[1].definition = 0.3;  // 0.1 + 2 × 0.3 = 0.7
  to_target[2].embedding = 0.4;
  const std::vector<std::vector<RelatednessParts>> between(3, std::vector<RelatednessParts>(3));
  // Labels 0 and 1 share a place whose best is 0.7; label 2 is alone.
  const std::vector<double> s = CombinedScores(to_target, between, {{0, 1}}, config);
  EXPECT_NEAR(s[0], (0.2 + 0.5 * 0.7) / 0.5, 1e-12);
  EXPECT_NEAR(s[1], (0.7 + 0.5 * 0.7) / 0.5, 1e-12);
  EXPECT_NEAR(s[2], (0.4 + 0.5 * 0.4) / 0.5, 1e-12);
  // Hubness: each label loses the mean of its k best relatedness to the others.
  config.place_weight = 0;
  config.hubness_weight = 1;
  config.hubness_neighbours = 1;
  std::vector<std::vector<RelatednessParts>> hubs(3, std::vector<RelatednessParts>(3));
  hubs[0][2].embedding = hubs[2][0].embedding = 0.3;
  const std::vector<double> h = CombinedScores(to_target, hubs, {}, config);
  EXPECT_NEAR(h[0], (0.2 - 0.3) / 0.5, 1e-12);
  EXPECT_NEAR(h[1], 0.7 / 0.5, 1e-12);
  EXPECT_NEAR(h[2], (0.4 - 0.3) / 0.5, 1e-12);
}

TEST(CombinedScoresTest, HubnessPenaltyIsTheMeanOfTheKMostRelatedOthers) {
  const std::vector<std::vector<double>> related = {
      {0, 0.9, 0.1, 0.5}, {0.9, 0, 0.2, 0.3}, {0.1, 0.2, 0, -0.4}, {0.5, 0.3, -0.4, 0}};
  const std::vector<double> two = HubnessPenalties(related, 2);
  EXPECT_NEAR(two[0], (0.9 + 0.5) / 2, 1e-12);
  EXPECT_NEAR(two[1], (0.9 + 0.3) / 2, 1e-12);
  EXPECT_NEAR(two[2], (0.2 + 0.1) / 2, 1e-12);
  EXPECT_NEAR(two[3], (0.5 + 0.3) / 2, 1e-12);
  // k beyond the others there are means all of them; a lone label has none.
  EXPECT_NEAR(HubnessPenalties(related, 10)[2], (0.1 + 0.2 - 0.4) / 3, 1e-12);
  EXPECT_EQ(HubnessPenalties({{0}}, 10), std::vector<double>{0});
}

TEST(OfflineScorerTest, KeptHubnessOfAMemoryGivesTheSameDistributionAsAFreshScorer) {
  // Two memories of the same size, asked about in turn: each must get its own penalties.
  const std::vector<std::vector<std::string>> memories = {
      {"hammer", "shovel", "water tap", "harvest bin", "saw"},
      {"feed bag", "tractor", "hose", "toolbox", "seed tray"}};
  for (const char* target : {"nails", "bucket", "hose"}) {
    for (const std::vector<std::string>& seen : memories) {
      auto kept = Scorer().ScoreObjects(target, seen, absl::InfiniteFuture());
      auto fresh = OfflineScorer::Load(DefaultEmbeddingsPath(), "/usr/share/wordnet");
      ASSERT_TRUE(kept.ok() && fresh.ok());
      auto first = (*fresh)->ScoreObjects(target, seen, absl::InfiniteFuture());
      ASSERT_TRUE(first.ok());
      for (size_t i = 0; i < seen.size(); ++i) {
        EXPECT_DOUBLE_EQ(kept->scores[i].probability, first->scores[i].probability) << target;
      }
    }
  }
}

TEST(WordNetTest, LemmasAreTheWholeNounIndexSorted) {
  const std::vector<std::string> lemmas = Scorer().wordnet()->Lemmas();
  EXPECT_EQ(lemmas.size(), 117798u);  // WordNet 3.0's index.noun
  EXPECT_TRUE(std::is_sorted(lemmas.begin(), lemmas.end()));
  EXPECT_TRUE(std::binary_search(lemmas.begin(), lemmas.end(), "water_tap"));
  EXPECT_FALSE(std::binary_search(lemmas.begin(), lemmas.end(), "water tap"));
}

TEST(OfflineScorerTest, RelatingANewMemoryPastItsDeadlineSaysSo) {
  auto scorer = OfflineScorer::Load(DefaultEmbeddingsPath(), "/usr/share/wordnet");
  ASSERT_TRUE(scorer.ok());
  auto late = (*scorer)->ScoreObjects("nails", {"hammer", "shovel"}, absl::InfinitePast());
  EXPECT_EQ(late.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_THAT(std::string(late.status().message()), testing::HasSubstr("2 seen labels"));
}

TEST(OfflineScorerConfigTest, RefusesNegativeWeights) {
  OfflineScorerConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.place_weight = -1;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.hubness_neighbours = 0;
  EXPECT_FALSE(config.Validate().ok());
}

}  // namespace
}  // namespace losae::reasoning
