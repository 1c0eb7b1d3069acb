#include "services/reasoning/core/label_resolver.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::reasoning {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;
using ::testing::SizeIs;

const LabelResolver& Resolver() {
  static const LabelResolver* resolver = [] {
    auto scorer = OfflineScorer::Load(DefaultEmbeddingsPath(), "/usr/share/wordnet");
    EXPECT_TRUE(scorer.ok()) << scorer.status();
    std::shared_ptr<const OfflineScorer> shared(std::move(*scorer));
    return new LabelResolver(shared->wordnet(), shared);
  }();
  return *resolver;
}

const std::vector<std::string> kKnown = {"hammer",      "nails",        "wrench",     "pitchfork",
                                         "garden hose", "watering can", "screwdriver"};

LabelResolution Resolve(const std::string& text, size_t suggestions = 3) {
  absl::StatusOr<LabelResolution> r = Resolver().Resolve(text, kKnown, suggestions);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : LabelResolution{};
}

TEST(LabelResolverTest, ExactAndNormalizedForms) {
  EXPECT_EQ(Resolve("nails").match, LabelMatch::kExact);
  for (const char* text : {"Nails ", "NAIL", "hammers", "pitch fork", "Garden-Hose", "garden hoses",
                           "watering  cans"}) {
    const LabelResolution r = Resolve(text);
    EXPECT_EQ(r.match, LabelMatch::kNormalized) << text;
    EXPECT_FALSE(r.resolved.empty()) << text;
  }
  EXPECT_EQ(Resolve("Nails ").resolved, "nails");
  EXPECT_EQ(Resolve("pitch fork").resolved, "pitchfork");
  EXPECT_EQ(Resolve("garden hoses").resolved, "garden hose");
  // Compatibility forms (NFKC) read as typed: fullwidth letters, a ligature, a no-break space.
  EXPECT_EQ(Resolve("\xEF\xBC\xAE\xEF\xBC\xA1\xEF\xBC\xA9\xEF\xBC\xAC\xEF\xBC\xB3").resolved,
            "nails");  // ＮＡＩＬＳ
  EXPECT_EQ(Resolve("garden\xC2\xA0hose").resolved, "garden hose");
  EXPECT_EQ(CompatibilityNormalized("\xEF\xAC\x81le"), "file");  // ﬁle
  EXPECT_EQ(CompatibilityNormalized("plain ascii"), "plain ascii");
}

TEST(LabelResolverTest, WordNetSynonyms) {
  const LabelResolution spanner = Resolve("spanner");
  EXPECT_EQ(spanner.match, LabelMatch::kSynonym);
  EXPECT_EQ(spanner.resolved, "wrench");
  EXPECT_EQ(Resolve("Spanners").resolved, "wrench");
  EXPECT_EQ(Resolve("screw driver").resolved, "screwdriver");
}

TEST(LabelResolverTest, NothingMatchesAndTheNearestAreOffered) {
  const LabelResolution none = Resolve("unobtainium");
  EXPECT_EQ(none.match, LabelMatch::kNone);
  EXPECT_THAT(none.resolved, IsEmpty());
  EXPECT_THAT(none.suggestions, SizeIs(3));
  // A worker typing: the labels that begin with it come first.
  EXPECT_EQ(Resolve("scre").suggestions.front(), "screwdriver");
  EXPECT_EQ(Resolve("wat", 1).suggestions, std::vector<std::string>{"watering can"});
  // The resolved label is not suggested again.
  for (const std::string& s : Resolve("hammer").suggestions) EXPECT_NE(s, "hammer");
}

TEST(LabelResolverTest, BadInputIsRefused) {
  EXPECT_FALSE(Resolver().Resolve("", kKnown).ok());
  EXPECT_FALSE(Resolver().Resolve("---", kKnown).ok());
  EXPECT_FALSE(Resolver().Resolve("nails", {}).ok());
  EXPECT_FALSE(Resolver().Resolve("tab\there", kKnown).ok());
  EXPECT_THAT(Resolver().Resolve("drill", {"drill"})->suggestions, ElementsAre());
}

}  // namespace
}  // namespace losae::reasoning
