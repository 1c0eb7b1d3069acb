// The tablet's time estimate: the expected time of the stops ahead, as the default search counts
// it.
#include "common/search/time_left.h"

#include "gtest/gtest.h"

namespace losae::search {
namespace {

TimeModel Model() {
  TimeModel model;
  model.walk_speed_mps = 1.0;
  model.scan_seconds_per_stop = 4.0;
  model.scan_seconds_per_object = 6.0;
  model.find_seconds = 0.0;
  model.miss_rate = 0.0;
  return model;
}

TEST(TimeLeftTest, ACertainFindIsTheWalkTheScanAndTheWayHome) {
  // 10 m, a stop with two objects (4 + 12 s), and 10 m home.
  EXPECT_DOUBLE_EQ(ExpectedSecondsLeft(Model(), {{10, 2, 1.0, 10, {}}}, /*return_home=*/true), 36.0);
  EXPECT_DOUBLE_EQ(ExpectedSecondsLeft(Model(), {{10, 2, 1.0, 10, {}}}, /*return_home=*/false), 26.0);
}

TEST(TimeLeftTest, WeighsEachStopByTheChanceTheSearchEndsThere) {
  // Stop 1 ends at 10 s (6 m + 4 s), stop 2 at 10 + 5 + 10 = 25 s. Half the mass at each.
  const std::vector<LegAhead> ahead = {{6, 0, 0.5, 0, {}}, {5, 1, 0.5, 0, {}}};
  EXPECT_DOUBLE_EQ(ExpectedSecondsLeft(Model(), ahead, false), 0.5 * 10 + 0.5 * 25);
  // Mass beyond the give-up stop: the search then ends, unfound, after the last stop ahead.
  EXPECT_DOUBLE_EQ(ExpectedSecondsLeft(Model(), {{6, 0, 0.5, 0, {}}, {5, 1, 0.2, 0, {}}}, false),
                   0.5 * 10 + 0.2 * 25 + 0.3 * 25);
}

TEST(TimeLeftTest, AMissedTargetKeepsTheSearchGoing) {
  TimeModel model = Model();
  model.miss_rate = 0.5;
  // The target at stop 1 is seen half the time; otherwise the search ends after stop 2.
  EXPECT_DOUBLE_EQ(ExpectedSecondsLeft(model, {{6, 0, 1.0, 0, {}}, {5, 1, 0.0, 0, {}}}, false),
                   0.5 * 10 + 0.5 * 25);
}

TEST(TimeLeftTest, NothingAheadIsNoTimeAndMatchesThePlannersExpectedSeconds) {
  EXPECT_DOUBLE_EQ(ExpectedSecondsLeft(Model(), {}, true), 0.0);
  // The planner's expected_seconds: Σ legs (walk + scan) × P(not found before the leg).
  TimeModel model = Model();
  model.miss_rate = 0.1;
  const std::vector<LegAhead> ahead = {{3, 1, 0.6, 0, {}}, {4, 2, 0.3, 0, {}}, {2, 0, 0.1, 0, {}}};
  const double legs[] = {3 + 10, 4 + 16, 2 + 4};
  const double planner = legs[0] * 1.0 + legs[1] * (1 - 0.9 * 0.6) + legs[2] * (1 - 0.9 * 0.9);
  EXPECT_NEAR(ExpectedSecondsLeft(model, ahead, false), planner, 1e-12);
}

TEST(TimeLeftTest, ALegsOwnLookSecondsReplaceThePlainScan) {
  // Side views or a look round: 10 m and 14.5 s of looks instead of the scan of its one object.
  EXPECT_DOUBLE_EQ(ExpectedSecondsLeft(Model(), {{10, 1, 1.0, 0, 14.5}}, false), 24.5);
}

TEST(TimeLeftTest, TheMedianAndThe90thPercentileOfTheSameOutcomes) {
  // Ends at 10 s with 0.5, at 25 s with 0.3, unfound at 25 s with 0.2: median 10, p90 25.
  const std::vector<LegAhead> ahead = {{6, 0, 0.5, 0, {}}, {5, 1, 0.3, 0, {}}};
  const SecondsLeft left = SecondsLeftDistribution(Model(), ahead, false);
  EXPECT_DOUBLE_EQ(left.mean, 0.5 * 10 + 0.5 * 25);
  EXPECT_DOUBLE_EQ(left.median, 10);
  EXPECT_DOUBLE_EQ(left.p90, 25);
  // Half the outcomes are the median, half 15 s beyond it: "10 s, give or take 7.5".
  EXPECT_DOUBLE_EQ(left.expected_error, 0.5 * 15);
  // Homeward walks reorder the outcomes: a find at the first stop, 30 m from home, ends after
  // one at the second, 0 m from home.
  const std::vector<LegAhead> home = {{6, 0, 0.6, 30, {}}, {5, 1, 0.4, 0, {}}};
  const SecondsLeft back = SecondsLeftDistribution(Model(), home, true);
  EXPECT_DOUBLE_EQ(back.median, 40);  // 0.4 at 25 s, then 0.6 at 40 s
  EXPECT_DOUBLE_EQ(back.p90, 40);
  EXPECT_DOUBLE_EQ(back.expected_error, 0.4 * 15);
  EXPECT_DOUBLE_EQ(SecondsLeftDistribution(Model(), {}, true).p90, 0.0);
}

TEST(TimeLeftTest, ValidateNamesWhatIsWrong) {
  TimeModel model;
  EXPECT_TRUE(model.Validate().ok());
  model.walk_speed_mps = 0;
  EXPECT_NE(model.Validate().message().find("walk_speed_mps"), absl::string_view::npos);
  model = TimeModel();
  model.miss_rate = 1;
  EXPECT_FALSE(model.Validate().ok());
}

}  // namespace
}  // namespace losae::search
