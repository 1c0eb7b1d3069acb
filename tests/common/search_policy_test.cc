// The search policy on its own, with a planner that orders stops by their probability (the
// policy's contract with any planner): the give-up rule, what an empty stop does, re-planning and
// revisits, the second pass, the stop bound, a planner's own belief, and errors.
#include "common/search/search_policy.h"

#include <algorithm>
#include <map>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::search {
namespace {

using ::testing::ElementsAre;

// Stops by descending s(w) (ties by id), scores normalised, like the planning service; records
// every input.
class ByProbability final : public StopPlanner {
 public:
  absl::StatusOr<std::vector<OrderedStop>> Plan(const PlanInput& input) override {
    inputs.push_back(input);
    if (fail) return absl::UnavailableError("planning is down");
    std::map<std::string, double> mass;
    double total = 0;
    for (const Candidate& c : input.objects) {
      if (c.probability <= 0) continue;
      mass[c.waypoint_id] += c.probability;
      total += c.probability;
    }
    std::vector<OrderedStop> stops;
    for (const auto& [w, m] : mass)
      stops.push_back({w, own_belief.count(w) ? own_belief[w] : m / total});
    std::stable_sort(stops.begin(), stops.end(),
                     [](const OrderedStop& a, const OrderedStop& b) { return a.score > b.score; });
    return stops;
  }
  std::vector<PlanInput> inputs;
  std::map<std::string, double> own_belief;
  bool fail = false;
};

// a: 0.5 (two objects), b: 0.3, c: 0.2.
std::vector<Candidate> Candidates() {
  return {{"hammer", "a", 0.3}, {"tool table", "a", 0.2}, {"hose", "b", 0.3}, {"rake", "c", 0.2}};
}

// Visits until the policy ends, the target never seen; returns the waypoints visited.
std::vector<std::string> SearchInVain(SearchPolicy& policy, std::vector<Visit>* visits = nullptr) {
  std::vector<std::string> order;
  std::string here = "start";
  for (;;) {
    absl::StatusOr<std::optional<Visit>> next = policy.Next(here);
    EXPECT_TRUE(next.ok()) << next.status();
    if (!next.ok() || !next->has_value()) break;
    order.push_back((*next)->waypoint_id);
    if (visits != nullptr) visits->push_back(**next);
    here = (*next)->waypoint_id;
    EXPECT_TRUE(policy.SearchedInVain(**next).ok());
  }
  return order;
}

SearchConfig FirstPassOnly() {
  SearchConfig config;
  config.side_views = SideViews::kNever;
  return config;
}

TEST(SearchPolicyTest, WalksThePlanAndGivesUpAtTheStopMass) {
  ByProbability planner;
  SearchConfig config = FirstPassOnly();
  config.stop_mass = 0.75;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  EXPECT_EQ(policy.stop_count(), 3);
  EXPECT_EQ(policy.max_stops(), 4 * 3 + 1);
  EXPECT_DOUBLE_EQ(policy.first_belief().at("a"), 0.5);
  std::vector<Visit> visits;
  // a (0.5) and b (0.3) hold 0.8 ≥ 0.75: c is never visited.
  EXPECT_THAT(SearchInVain(policy, &visits), ElementsAre("a", "b"));
  EXPECT_EQ(policy.ending(), Ending::kGaveUp);
  EXPECT_NEAR(policy.progress(), 0.8, 1e-12);
  EXPECT_EQ(visits[1].index, 2);
  EXPECT_DOUBLE_EQ(visits[1].probability, 0.3);
  EXPECT_TRUE(visits[0].from_waypoint);
  EXPECT_FALSE(visits[0].side_views);
  EXPECT_EQ(planner.inputs.size(), 1u);  // no re-planning without replan
}

TEST(SearchPolicyTest, ExhaustsEveryStopBelowTheStopMass) {
  ByProbability planner;
  SearchConfig config = FirstPassOnly();
  config.stop_mass = 1.0;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  EXPECT_THAT(SearchInVain(policy), ElementsAre("a", "b", "c"));
  // 0.5 + 0.3 + 0.2 reaches 1 within rounding: either ending is the end of the search.
  EXPECT_NE(policy.ending(), Ending::kSearching);
}

TEST(SearchPolicyTest, AnEmptyStopKeepsTheMissChanceAndTheRestIsPlannedFromThere) {
  ByProbability planner;
  SearchConfig config = FirstPassOnly();
  config.replan = true;
  config.miss_rate = 0.1;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  absl::StatusOr<std::optional<Visit>> first = policy.Next("start");
  ASSERT_TRUE(first.ok() && first->has_value());
  EXPECT_EQ((*first)->waypoint_id, "a");
  ASSERT_TRUE(policy.SearchedInVain(**first).ok());
  ASSERT_EQ(planner.inputs.size(), 2u);
  const PlanInput& replanned = planner.inputs[1];
  EXPECT_EQ(replanned.start_waypoint_id, "a");
  // Without revisits the searched stop leaves the plan; b and c keep their proportions: after
  // renormalising over 0.05 + 0.3 + 0.2 = 0.55, b holds 0.3 / 0.55 split as its one object.
  std::map<std::string, double> mass;
  for (const Candidate& c : replanned.objects) mass[c.waypoint_id] += c.probability;
  EXPECT_EQ(mass.count("a"), 0u);
  EXPECT_NEAR(mass["b"], 0.3 / 0.55, 1e-12);
  EXPECT_NEAR(mass["c"], 0.2 / 0.55, 1e-12);
}

TEST(SearchPolicyTest, ObjectivesThatWeighProbabilityMayGoBackToASearchedStop) {
  ByProbability planner;
  SearchConfig config = FirstPassOnly();
  config.replan = true;
  config.revisit_searched = true;
  config.miss_rate = 0.5;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  absl::StatusOr<std::optional<Visit>> first = policy.Next("start");
  ASSERT_TRUE(policy.SearchedInVain(**first).ok());
  // Not straight back to where the robot stands: the plan from a holds b and c.
  std::map<std::string, double> mass;
  for (const Candidate& c : planner.inputs[1].objects) mass[c.waypoint_id] += c.probability;
  EXPECT_EQ(mass.count("a"), 0u);
  // After b is searched in vain too, a (0.25 of 0.75 → 0.25 / 0.6) is back in the plan beside c.
  absl::StatusOr<std::optional<Visit>> second = policy.Next("a");
  ASSERT_EQ((*second)->waypoint_id, "b");
  ASSERT_TRUE(policy.SearchedInVain(**second).ok());
  mass.clear();
  for (const Candidate& c : planner.inputs[2].objects) mass[c.waypoint_id] += c.probability;
  EXPECT_NEAR(mass["a"], 0.25 / (0.25 + 0.15 + 0.2), 1e-12);
  EXPECT_NEAR(mass["c"], 0.2 / (0.25 + 0.15 + 0.2), 1e-12);
  EXPECT_EQ(mass.count("b"), 0u);
}

TEST(SearchPolicyTest, TheSecondPassSearchesTheStopsAgainFromBesideTheirObjects) {
  ByProbability planner;
  SearchConfig config;  // second_pass
  config.stop_mass = 0.75;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  std::vector<Visit> visits;
  // First pass a, b (give up at 0.8); second pass over {a, b} with 0.5/0.8 and 0.3/0.8: a alone
  // holds 0.625 < 0.75, so both again.
  EXPECT_THAT(SearchInVain(policy, &visits), ElementsAre("a", "b", "a", "b"));
  EXPECT_TRUE(visits[2].second_pass);
  EXPECT_FALSE(visits[2].from_waypoint);
  EXPECT_TRUE(visits[2].side_views);
  EXPECT_EQ(visits[3].index, 4);
  EXPECT_EQ(planner.inputs.size(), 2u);
  EXPECT_EQ(planner.inputs[1].start_waypoint_id, "b");
  EXPECT_TRUE(policy.in_second_pass());
  // Side views at every stop instead: one pass, with both kinds of look.
  ByProbability once;
  config.side_views = SideViews::kEveryStop;
  SearchPolicy every(config, Candidates(), &once);
  ASSERT_TRUE(every.Begin("start").ok());
  visits.clear();
  EXPECT_THAT(SearchInVain(every, &visits), ElementsAre("a", "b"));
  EXPECT_TRUE(visits[0].from_waypoint && visits[0].side_views);
}

// a holds 0.8 with one object, b and c 0.1 each; every stop `leg_m` from every other.
SearchCosts EvenlySpaced(double leg_m) {
  SearchCosts costs;  // 1 m/s, a scan of 4 s + 6 s per object; side views 0.9 m, 1.1 rad
  costs.distance_m = [leg_m](const std::string& from, const std::string& to) {
    return from == to ? 0.0 : leg_m;
  };
  costs.objects_at = {{"a", 1}, {"b", 1}, {"c", 1}};
  return costs;
}

TEST(SearchPolicyTest, SideViewsComeAtOnceWhereTheyAreWorthTheirTime) {
  const std::vector<Candidate> likely_a = {{"keyboard", "a", 0.8}, {"hose", "b", 0.1},
                                           {"rake", "c", 0.1}};
  SearchConfig config;  // miss rate 0.1, give up at 0.95
  config.side_views = SideViews::kWhenWorthIt;
  // Far apart: a missed look at a leaves it 0.29 likely, and coming back takes 80 s (b, c and the
  // walk back) against 14.5 s for the side views: they come at once, and a is not searched again.
  ByProbability planner;
  SearchPolicy far(config, likely_a, &planner);
  far.set_costs(EvenlySpaced(20));
  ASSERT_TRUE(far.Begin("start").ok());
  std::vector<Visit> visits;
  EXPECT_THAT(SearchInVain(far, &visits), ElementsAre("a", "b", "c", "b", "c"));
  EXPECT_TRUE(visits[0].from_waypoint && visits[0].side_views && !visits[0].second_pass);
  // b, left 0.05 likely, and c, after which the search turns back at once: not worth it.
  EXPECT_FALSE(visits[1].side_views);
  EXPECT_FALSE(visits[2].side_views);
  EXPECT_TRUE(visits[3].second_pass && visits[3].side_views && !visits[3].from_waypoint);
  // Close together, coming back costs 23 s: the side views wait for the second pass.
  ByProbability near_planner;
  SearchPolicy near(config, likely_a, &near_planner);
  near.set_costs(EvenlySpaced(1));
  ASSERT_TRUE(near.Begin("start").ok());
  visits.clear();
  EXPECT_THAT(SearchInVain(near, &visits), ElementsAre("a", "b", "c", "a", "b", "c"));
  EXPECT_FALSE(visits[0].side_views);
  // Without costs, likewise.
  ByProbability plain_planner;
  SearchPolicy plain(config, likely_a, &plain_planner);
  ASSERT_TRUE(plain.Begin("start").ok());
  EXPECT_THAT(SearchInVain(plain), ElementsAre("a", "b", "c", "a", "b", "c"));
  // Under second_pass, with costs: the side views wait.
  config.side_views = SideViews::kSecondPass;
  ByProbability second_planner;
  SearchPolicy second(config, likely_a, &second_planner);
  second.set_costs(EvenlySpaced(20));
  ASSERT_TRUE(second.Begin("start").ok());
  EXPECT_THAT(SearchInVain(second), ElementsAre("a", "b", "c", "a", "b", "c"));
  // A detector that never misses: nothing to look again for.
  config.side_views = SideViews::kWhenWorthIt;
  config.miss_rate = 0;
  ByProbability sure_planner;
  SearchPolicy sure(config, likely_a, &sure_planner);
  sure.set_costs(EvenlySpaced(20));
  ASSERT_TRUE(sure.Begin("start").ok());
  visits.clear();
  (void)SearchInVain(sure, &visits);
  EXPECT_FALSE(visits[0].side_views);
}

TEST(SearchPolicyTest, TheStopLimitBoundsEndlessRevisits) {
  ByProbability planner;
  SearchConfig config = FirstPassOnly();
  config.replan = true;
  config.revisit_searched = true;
  config.stop_mass = 1.0;
  config.miss_rate = 0.9;  // every stop stays likely: the planner would send the robot back forever
  config.max_stops_per_stop = 2;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  EXPECT_EQ(SearchInVain(policy).size(), 7u);  // 2 · 3 + 1
  EXPECT_EQ(policy.ending(), Ending::kStopLimit);
}

TEST(SearchPolicyTest, GivesUpOnThePlannersOwnBelief) {
  ByProbability planner;
  // Room Search's belief: c's room is the likely one, whatever the objects say.
  planner.own_belief = {{"a", 0.05}, {"b", 0.05}, {"c", 0.9}};
  SearchConfig config = FirstPassOnly();
  config.stop_mass = 0.9;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  EXPECT_THAT(SearchInVain(policy), ElementsAre("c"));
  EXPECT_EQ(policy.ending(), Ending::kGaveUp);
}

TEST(SearchPolicyTest, NothingToSearchAndPlannerErrorsAreReported) {
  ByProbability planner;
  SearchPolicy nothing(FirstPassOnly(), {{"hammer", "a", 0.0}}, &planner);
  EXPECT_EQ(nothing.Begin("start").code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_TRUE(planner.inputs.empty());
  planner.fail = true;
  SearchPolicy down(FirstPassOnly(), Candidates(), &planner);
  EXPECT_EQ(down.Begin("start").code(), absl::StatusCode::kUnavailable);
}

TEST(SearchConfigTest, ValidatesAndParsesSideViews) {
  EXPECT_TRUE(SearchConfig().Validate().ok());
  SearchConfig bad;
  bad.stop_mass = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = SearchConfig();
  bad.miss_rate = 1;
  EXPECT_FALSE(bad.Validate().ok());
  EXPECT_EQ(*ParseSideViews("every_stop"), SideViews::kEveryStop);
  EXPECT_EQ(*ParseSideViews("when_worth_it"), SideViews::kWhenWorthIt);
  EXPECT_EQ(ParseSideViews("sometimes").status().code(), absl::StatusCode::kInvalidArgument);
}

// What the tablet's estimate is built on: the stops still to come, up to the give-up stop, with
// the chance the target is at each given that it has not been found.
TEST(SearchPolicyTest, AheadListsTheStopsToComeUpToTheGiveUpStop) {
  ByProbability planner;
  SearchConfig config = FirstPassOnly();
  config.stop_mass = 0.75;
  config.miss_rate = 0.1;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  // Before the first stop: a (0.5) and b (0.3) reach 0.75, so c is not ahead.
  std::vector<StopAhead> ahead = policy.Ahead(/*current_unsearched=*/false);
  ASSERT_EQ(ahead.size(), 2u);
  EXPECT_EQ(ahead[0].waypoint_id, "a");
  EXPECT_DOUBLE_EQ(ahead[0].probability, 0.5);
  EXPECT_EQ(ahead[1].waypoint_id, "b");
  absl::StatusOr<std::optional<Visit>> first = policy.Next("start");
  ASSERT_TRUE(first.ok() && first->has_value());
  // Walking to a: it is still ahead.
  ahead = policy.Ahead(/*current_unsearched=*/true);
  ASSERT_EQ(ahead.size(), 2u);
  EXPECT_EQ(ahead[0].waypoint_id, "a");
  ASSERT_TRUE(policy.SearchedInVain(**first).ok());
  // a searched in vain keeps the miss chance: 0.05 against 0.3 + 0.2.
  ahead = policy.Ahead(/*current_unsearched=*/false);
  ASSERT_EQ(ahead.size(), 1u);
  EXPECT_EQ(ahead[0].waypoint_id, "b");
  EXPECT_NEAR(ahead[0].probability, 0.3 / 0.55, 1e-12);
  ASSERT_TRUE(policy.Next("a").ok());
  ASSERT_TRUE(policy.SearchedInVain({"b", 2, 0.3}).ok());
  EXPECT_EQ(policy.ending(), Ending::kGaveUp);
  EXPECT_TRUE(policy.Ahead(false).empty());
}

}  // namespace
}  // namespace losae::search
