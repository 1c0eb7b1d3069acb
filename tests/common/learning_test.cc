// What the search learns from finished episodes: the belief's calibration and the robot's time
// model. Without gRPC.
#include <cmath>
#include <random>

#include "common/search/calibration.h"
#include "common/search/time_learning.h"
#include "gtest/gtest.h"

namespace losae::search {
namespace {

// A scorer that ranks right but is too timid: the true waypoint is drawn from p^3 (normalised),
// while the belief says p. The fit should sharpen it.
std::vector<CalibrationSample> TimidScorerSamples(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<CalibrationSample> samples;
  for (int i = 0; i < n; ++i) {
    CalibrationSample s;
    std::vector<double> sharp;
    for (int w = 0; w < 6; ++w) {
      const double p = std::uniform_real_distribution<double>(0.05, 1.0)(rng);
      s.belief.push_back({"l" + std::to_string(w), "w" + std::to_string(w), p});
      sharp.push_back(p * p * p);
    }
    std::discrete_distribution<int> truth(sharp.begin(), sharp.end());
    s.true_waypoint = "w" + std::to_string(truth(rng));
    samples.push_back(s);
  }
  return samples;
}

TEST(CalibrationTest, TheIdentityLeavesTheBeliefAsItWas) {
  const std::vector<Candidate> belief = {{"a", "w0", 0.2}, {"b", "w1", 0.6}};
  const std::vector<Candidate> out = Calibrate(belief, {});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].probability, 0.2, 1e-12);
  EXPECT_NEAR(out[1].probability, 0.6, 1e-12);
}

TEST(CalibrationTest, APowerSharpensAndAMixFlattensKeepingTheTotal) {
  const std::vector<Candidate> belief = {{"a", "w0", 0.2}, {"b", "w1", 0.6}};
  const std::vector<Candidate> sharp = Calibrate(belief, {2.0, 0.0, 0});
  EXPECT_NEAR(sharp[0].probability, 0.8 * 0.04 / 0.40, 1e-12);  // 0.2², 0.6² of total 0.8
  EXPECT_NEAR(sharp[0].probability + sharp[1].probability, 0.8, 1e-12);
  const std::vector<Candidate> flat = Calibrate(belief, {1.0, 0.5, 0});
  EXPECT_NEAR(flat[0].probability, 0.8 * (0.5 * 0.25 + 0.25), 1e-12);
  EXPECT_GT(flat[0].probability, belief[0].probability);
}

TEST(CalibrationTest, TheFitSharpensATimidScorerAndRaisesTheMassOnTheTruth) {
  const std::vector<CalibrationSample> train = TimidScorerSamples(400, 1);
  const BeliefCalibration fit = FitCalibration(train);
  EXPECT_EQ(fit.episodes, 400);
  EXPECT_GT(fit.exponent, 2.0);
  EXPECT_LT(fit.exponent, 4.0);
  const std::vector<CalibrationSample> test = TimidScorerSamples(400, 2);
  EXPECT_GT(MeanLogLikelihood(test, fit), MeanLogLikelihood(test, {}) + 0.05);
}

TEST(CalibrationTest, AnOverconfidentScorerIsSoftenedOrMixed) {
  // The belief puts 0.9 on w0; the target is there one time in three.
  std::vector<CalibrationSample> samples;
  for (int i = 0; i < 30; ++i) {
    samples.push_back({{{"a", "w0", 0.9}, {"b", "w1", 0.05}, {"c", "w2", 0.05}},
                       i % 3 == 0 ? "w0" : (i % 3 == 1 ? "w1" : "w2")});
  }
  const BeliefCalibration fit = FitCalibration(samples);
  const std::vector<Candidate> out = Calibrate(samples[0].belief, fit);
  EXPECT_LT(out[0].probability, 0.5);
  EXPECT_GT(MeanLogLikelihood(samples, fit), MeanLogLikelihood(samples, {}));
}

TEST(CalibrationTest, AFarmFallsBackToTheGlobalCalibrationBelowTheMinimum) {
  const BeliefCalibration global{1.5, 0.02, 0};
  const std::vector<CalibrationSample> few = TimidScorerSamples(4, 3);
  const BeliefCalibration used = FarmCalibration(few, global, 10);
  EXPECT_DOUBLE_EQ(used.exponent, 1.5);
  EXPECT_EQ(used.episodes, 0);
  const BeliefCalibration learned = FarmCalibration(TimidScorerSamples(40, 3), global, 10);
  EXPECT_EQ(learned.episodes, 40);
  // Shrunk towards the global one: between it and the farm's own fit.
  const BeliefCalibration own = FitCalibration(TimidScorerSamples(40, 3));
  EXPECT_GT(learned.exponent, global.exponent);
  EXPECT_LT(learned.exponent, own.exponent);
  // A target found where nothing was remembered says nothing about the objects' calibration.
  std::vector<CalibrationSample> elsewhere = TimidScorerSamples(12, 4);
  for (CalibrationSample& s : elsewhere) s.true_waypoint = "nowhere";
  EXPECT_EQ(FarmCalibration(elsewhere, global, 10).episodes, 0);
  EXPECT_EQ(FitCalibration(elsewhere).exponent, 1.0);
}

TEST(SearchTailTest, APriorUntilTheMinimumThenWhatTheFarmShows) {
  const SearchTail prior{0.1, 0.1, 0};
  std::vector<CalibrationSample> samples = TimidScorerSamples(40, 5);
  const SearchTail few = FarmTail({samples.begin(), samples.begin() + 9}, prior, 10);
  EXPECT_DOUBLE_EQ(few.miss_rate, 0.1);
  EXPECT_DOUBLE_EQ(few.unremembered_mass, 0.1);
  EXPECT_EQ(few.episodes, 0);
  // Forty finds, each at the first look and by a remembered object: both masses fall from the
  // prior's tenth towards none, the prior still worth its twenty episodes.
  const SearchTail clean = FarmTail(samples, prior, 10);
  EXPECT_EQ(clean.episodes, 40);
  EXPECT_NEAR(clean.miss_rate, 2.0 / 60, 1e-12);
  EXPECT_NEAR(clean.unremembered_mass, 2.0 / 60, 1e-12);
  // A farm whose looks miss one time in two (each find after one search in vain) and whose
  // targets lie by no remembered object one time in four.
  for (size_t i = 0; i < samples.size(); ++i) {
    samples[i].vain_searches = 1;
    if (i % 4 == 0) samples[i].true_waypoint = "nowhere";
  }
  const SearchTail rough = FarmTail(samples, prior, 10);
  EXPECT_NEAR(rough.miss_rate, (40 + 2.0) / (80 + 20), 1e-12);
  EXPECT_NEAR(rough.unremembered_mass, (10 + 2.0) / 60, 1e-12);
  EXPECT_GT(rough.miss_rate, prior.miss_rate);
  EXPECT_TRUE(rough.Validate().ok());
  EXPECT_NE((SearchTail{1.0, 0.1, 0}).Validate().message().find("miss_rate"), std::string::npos);
  EXPECT_NE((SearchTail{0.1, -0.1, 0}).Validate().message().find("unremembered"),
            std::string::npos);
}

TEST(CalibrationTest, ValidateNamesWhatIsWrong) {
  EXPECT_TRUE(BeliefCalibration{}.Validate().ok());
  EXPECT_NE((BeliefCalibration{0, 0, 0}).Validate().message().find("exponent"), std::string::npos);
  EXPECT_NE((BeliefCalibration{1, 1, 0}).Validate().message().find("mix"), std::string::npos);
}

TEST(TimeLearningTest, ANewRobotIsPricedByTheDefaults) {
  const TimeModel defaults;
  const TimeModel model = LearnedTimeModel(defaults, {});
  EXPECT_DOUBLE_EQ(model.walk_speed_mps, defaults.walk_speed_mps);
  EXPECT_DOUBLE_EQ(model.scan_seconds_per_stop, defaults.scan_seconds_per_stop);
  EXPECT_DOUBLE_EQ(model.find_seconds, defaults.find_seconds);
}

TEST(TimeLearningTest, TheModelConvergesToWhatTheRobotDoes) {
  // A robot walking 0.5 m/s, scanning in 2 s + 10 s per object's looks (against the defaults'
  // 4 s + 6 s), 40 s per find.
  TimeObservations seen;
  for (int i = 0; i < 60; ++i) {
    const double metres = 5 + i % 7;
    seen.AddWalk(metres, metres / 0.5);
    const LookWork work{1, static_cast<double>(i % 4), i % 5 == 0 ? 3.0 : 0.0};
    seen.AddScan(work, 2 + 10 * work.object_looks + work.walk_m / 0.5, 0.5);
    if (i % 10 == 0) seen.AddFind(40);
  }
  const TimeModel model = LearnedTimeModel(TimeModel(), seen);
  EXPECT_NEAR(model.walk_speed_mps, 0.5, 0.03);
  EXPECT_NEAR(model.scan_seconds_per_stop, 2.0, 0.3);
  EXPECT_NEAR(model.scan_seconds_per_object, 10, 0.1);
  EXPECT_NEAR(model.find_seconds, 40 - 20.0 / 7, 0.5);  // 6 finds against 1 of the default
}

TEST(TimeLearningTest, ShortWalksAndNonsenseAreLeftOut) {
  TimeObservations seen;
  seen.AddWalk(0.3, 5);
  seen.AddWalk(5, 0);
  seen.AddWalk(std::nan(""), 3);
  seen.AddScan({0, 0, 0}, 3, 1);
  seen.AddFind(-1);
  EXPECT_EQ(seen.walks, 0);
  EXPECT_EQ(seen.scans, 0);
  EXPECT_EQ(seen.finds, 0);
}

TEST(TimeLearningTest, ObservationsPersistAsTextAndMerge) {
  TimeObservations a;
  a.AddWalk(10, 20);
  a.AddScan({1, 2, 0}, 8, 1);
  a.AddFind(30);
  absl::StatusOr<TimeObservations> back = TimeObservations::Decode(a.Encode());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->walks, 1);
  EXPECT_DOUBLE_EQ(back->walk_s, 20);
  EXPECT_DOUBLE_EQ(back->looks_y, 16);
  EXPECT_EQ(back->finds, 1);
  back->Merge(a);
  EXPECT_EQ(back->walks, 2);
  EXPECT_DOUBLE_EQ(back->walk_m, 20);
  EXPECT_FALSE(TimeObservations::Decode("walks=x").ok());
  EXPECT_FALSE(TimeObservations::Decode("speed=3").ok());
  EXPECT_FALSE(TimeObservations::Decode("walks=-2").ok());
}

TEST(TimeLearningTest, OldObservationsFadeOnceTheRobotHasALongHistory) {
  // 400 walks at 0.5 m/s, then 400 episodes of one walk at 1 m/s each.
  TimeObservations history;
  for (int i = 0; i < TimeObservations::kMaxRemembered; ++i) history.AddWalk(10, 20);
  for (int i = 0; i < TimeObservations::kMaxRemembered; ++i) {
    TimeObservations episode;
    episode.AddWalk(10, 10);
    history.Merge(episode);
  }
  EXPECT_EQ(history.walks, TimeObservations::kMaxRemembered);
  // Without fading, 0.67 m/s (all 800 walks alike); the recent pace weighs more.
  EXPECT_GT(LearnedTimeModel(TimeModel(), history).walk_speed_mps, 0.72);
}

TEST(EtaCorrectionTest, TooFewEpisodesCorrectNothing) {
  const EtaCorrection none = FitEtaCorrection({{10, 20, 5}, {10, 20, 6}}, 5);
  EXPECT_EQ(none.episodes, 0);
  EXPECT_DOUBLE_EQ(none.median_factor, 1.0);
  EXPECT_DOUBLE_EQ(none.p90_factor, 1.0);
}

TEST(EtaCorrectionTest, AnEstimateTwiceTooLongIsHalvedAndTheP90CoversNineInTen) {
  // The model says 100 s (p90 300 s); the episodes take 40..60 s, and one in five 60..200 s.
  std::vector<EtaRecord> records;
  std::mt19937_64 rng(5);
  for (int i = 0; i < 200; ++i) {
    const double actual = i % 5 == 4 ? std::uniform_real_distribution<double>(60, 200)(rng)
                                     : std::uniform_real_distribution<double>(40, 60)(rng);
    records.push_back({100, 300, actual});
  }
  const EtaCorrection c = FitEtaCorrection(records);
  EXPECT_EQ(c.episodes, 200);
  EXPECT_NEAR(c.median_factor, 0.53, 0.04);
  // Nine in ten episodes end within the corrected p90 on fresh episodes of the same kind.
  int within = 0;
  for (int i = 0; i < 1000; ++i) {
    const double actual = i % 5 == 4 ? std::uniform_real_distribution<double>(60, 200)(rng)
                                     : std::uniform_real_distribution<double>(40, 60)(rng);
    within += actual <= 100 * c.p90_factor;  // of the model's median
  }
  EXPECT_GE(within, 850);
  EXPECT_LE(within, 950);
  // The model's own p90 does not move the bound: it narrows once a farm's tail is learned, and a
  // factor of it fitted on the wider ones before would shrink the narrower ones after.
  std::vector<EtaRecord> narrowed = records;
  for (size_t i = narrowed.size() / 2; i < narrowed.size(); ++i) narrowed[i].p90_s = 150;
  EXPECT_DOUBLE_EQ(FitEtaCorrection(narrowed).p90_factor, c.p90_factor);
  // Nonsense records are left out.
  records.push_back({0, 10, 5});
  records.push_back({10, std::nan(""), 5});
  EXPECT_EQ(FitEtaCorrection(records).episodes, 200);
}

}  // namespace
}  // namespace losae::search
