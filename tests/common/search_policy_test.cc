// The search policy on its own, with a planner that orders stops by their probability (the
// policy's contract with any planner): the give-up rule, what an empty stop does, re-planning and
// revisits, the second pass, the stop bound, a planner's own belief, and errors.
#include "common/search/search_policy.h"

#include "common/search/outcome.h"

#include <algorithm>
#include <map>
#include <set>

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

// The planned search with a give-up mass (the evaluation's ablation; the coverage tests below
// have stop_mass 1).
SearchConfig GivingUp() {
  SearchConfig config;
  config.stop_mass = 0.95;
  return config;
}

SearchConfig FirstPassOnly() {
  SearchConfig config = GivingUp();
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
  costs.time.scan_seconds_per_object = 6;  // the figures below are at 6 s
  costs.distance_m = [leg_m](const std::string& from, const std::string& to) {
    return from == to ? 0.0 : leg_m;
  };
  costs.objects_at = {{"a", 1}, {"b", 1}, {"c", 1}};
  return costs;
}

TEST(SearchPolicyTest, SideViewsComeAtOnceWhereTheyAreWorthTheirTime) {
  const std::vector<Candidate> likely_a = {{"keyboard", "a", 0.8}, {"hose", "b", 0.1},
                                           {"rake", "c", 0.1}};
  SearchConfig config = GivingUp();  // miss rate 0.1, give up at 0.95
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
  // Unless the keyboard at a hides most of where the target may lie by it: then a missed look
  // leaves a 0.72 likely, and its side views come at once however near the rest is. Only its
  // own: the stop's other object, which the belief gives nothing, is not worth them; and the stop
  // keeps its second pass for that one.
  const std::vector<Candidate> keyboard_and_mug = {{"keyboard", "a", 0.8}, {"mug", "a", 0.0},
                                                   {"hose", "b", 0.1}, {"rake", "c", 0.1}};
  ByProbability hidden_planner;
  SearchPolicy hidden(config, keyboard_and_mug, &hidden_planner);
  SearchCosts behind = EvenlySpaced(1);
  behind.objects_at["a"] = 2;
  behind.stop_objects = {{"a", {{"keyboard", 0.8, 0.6}, {"mug", 0.0, 0.6}}}};
  EXPECT_NEAR(behind.MissAt("a", 0.1), 0.64, 1e-12);
  EXPECT_EQ(behind.MissAt("b", 0.1), 0.1);
  hidden.set_costs(behind);
  ASSERT_TRUE(hidden.Begin("start").ok());
  visits.clear();
  EXPECT_THAT(SearchInVain(hidden, &visits), ElementsAre("a", "b", "c", "a", "b", "c"));
  EXPECT_TRUE(visits[0].side_views && !visits[0].second_pass);
  EXPECT_THAT(visits[0].side_view_labels, ElementsAre("keyboard"));
  EXPECT_TRUE(visits[3].second_pass && visits[3].side_views && visits[3].side_view_labels.empty());
  // One object's side views are priced as one object's.
  EXPECT_NEAR(VisitSeconds(behind, visits[0]) - VisitSeconds(behind, visits[1]),
              SideViewSeconds(behind.time, behind.looks, 1) + ScanSeconds(behind.time, 2) -
                  ScanSeconds(behind.time, 1),
              1e-9);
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
  config.planned_mass = 1.0;  // the planned pass never ends by mass
  config.miss_rate = 0.9;  // every stop stays likely: the planner would send the robot back forever
  config.max_stops_per_stop = 2;
  SearchPolicy policy(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  // 2 · 3 + 1 planned stops, all at a and b (each stays the likeliest); then the coverage tail's
  // one place never searched, c.
  std::vector<Visit> visits;
  const std::vector<std::string> order = SearchInVain(policy, &visits);
  ASSERT_EQ(order.size(), 8u);
  EXPECT_EQ(std::count(order.begin(), order.begin() + 7, "c"), 0);
  EXPECT_EQ(order[7], "c");
  EXPECT_TRUE(visits[7].coverage_tail);
  EXPECT_EQ(policy.ending(), Ending::kCoverageComplete);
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
  Visit b;
  b.waypoint_id = "b";
  b.index = 2;
  b.probability = 0.3;
  ASSERT_TRUE(policy.SearchedInVain(b).ok());
  EXPECT_EQ(policy.ending(), Ending::kGaveUp);
  EXPECT_TRUE(policy.Ahead(false).empty());
}


// The coverage rule: with stop_mass 1 a search ends NOT_FOUND only once every place was searched.
// The map: the three remembered stops, the start and two waypoints with nothing remembered, each
// 10 m from every other.
SearchPolicy CoveringSearch(SearchConfig config, std::vector<Candidate> candidates,
                            StopPlanner* planner) {
  SearchPolicy policy(config, std::move(candidates), planner);
  SearchCosts costs = EvenlySpaced(10);
  policy.set_costs(costs);
  policy.set_map_waypoints({"start", "a", "b", "c", "d", "e"});
  return policy;
}

TEST(SearchCoverageTest, SideViewsWeighWhenTheCoverageTailWouldComeBackForThem) {
  // a holds 0.6 with one object hiding a tenth of where the target may lie by it: a missed look
  // leaves a 0.22 likely, and its side views (14.5 s) pay once coming back takes over 50.8 s.
  // b and c take 40 s and the walk back 10 s: not worth it when the tail comes back at once. When
  // the places where nothing is remembered hold half the belief, the tail looks round c first
  // (0.083 there over its look round's 25 s pays more per second than a's side views, 0.03
  // over 24.5 s) and side-views it in the same visit: back only after that, and a's side views
  // come at once.
  const auto first_visit = [](double unremembered_mass) {
    ByProbability planner;
    SearchConfig config;  // covering
    config.side_views = SideViews::kWhenWorthIt;
    config.unremembered_mass = unremembered_mass;
    SearchPolicy policy(config, {{"keyboard", "a", 0.6}, {"hose", "b", 0.2}, {"rake", "c", 0.2}},
                        &planner);
    SearchCosts costs = EvenlySpaced(10);
    costs.stop_objects = {{"a", {{"keyboard", 0.6, 0.1}}}};
    policy.set_costs(costs);
    policy.set_map_waypoints({"start", "a", "b", "c", "d", "e"});
    EXPECT_TRUE(policy.Begin("start").ok());
    absl::StatusOr<std::optional<Visit>> first = policy.Next("start");
    EXPECT_TRUE(first.ok() && first->has_value());
    return first.ok() && first->has_value() ? **first : Visit();
  };
  const Visit back_at_once = first_visit(0.02);
  EXPECT_EQ(back_at_once.waypoint_id, "a");
  EXPECT_FALSE(back_at_once.side_views);
  const Visit back_late = first_visit(0.5);
  EXPECT_EQ(back_late.waypoint_id, "a");
  EXPECT_TRUE(back_late.side_views && !back_late.second_pass);
}

TEST(SearchCoverageTest, AWrongBeliefStillSearchesEveryPlaceBeforeNotFound) {
  ByProbability planner;
  SearchConfig config;  // stop_mass 1: full coverage, side views when worth it
  ASSERT_EQ(config.stop_mass, 1.0);
  // Almost all of the belief on a; the target lies at e, where nothing is remembered.
  SearchPolicy policy = CoveringSearch(
      config, {{"keyboard", "a", 0.98}, {"hose", "b", 0.01}, {"rake", "c", 0.01}}, &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  std::vector<Visit> visits;
  const std::vector<std::string> order = SearchInVain(policy, &visits);
  EXPECT_EQ(policy.ending(), Ending::kCoverageComplete);
  EXPECT_TRUE(policy.Unsearched().empty());
  std::set<std::string> looked_around;
  for (const Visit& v : visits)
    if (v.look_around) looked_around.insert(v.waypoint_id);
  // Every waypoint is looked around, the stops too (their looks aim at what is remembered).
  EXPECT_THAT(looked_around, ElementsAre("a", "b", "c", "d", "e", "start"));
  // Every remembered stop was looked at from its waypoint, and from beside its objects too.
  for (const std::string w : {"a", "b", "c"}) {
    EXPECT_TRUE(std::any_of(visits.begin(), visits.end(),
                            [&](const Visit& v) { return v.waypoint_id == w && v.from_waypoint; }))
        << w;
    EXPECT_TRUE(std::any_of(visits.begin(), visits.end(),
                            [&](const Visit& v) { return v.waypoint_id == w && v.side_views; }))
        << w;
  }
  // A found target ends it: searching in vain until e, e is visited.
  EXPECT_NE(std::find(order.begin(), order.end(), "e"), order.end());
  // The tail starts where the belief is: a's side views, with the look round a in the same
  // visit (the robot stands there); b and c get their first looks (and looks round) later.
  ASSERT_GE(visits.size(), 2u);
  EXPECT_EQ(visits[1].waypoint_id, "a");
  EXPECT_TRUE(visits[1].side_views && visits[1].look_around && !visits[1].from_waypoint);
  EXPECT_EQ(std::count(order.begin(), order.end(), "a"), 2) << "each place once per kind of look";
}

// a's looks miss its keyboard, which held 0.6 of the belief: a target beside it is wherever it
// was carried. That share goes to the look rounds of the places not looked round yet (+0.108 each
// of start, b..e, 0.62 in all) and the planned stops left hold less (b and c, 0.36): the planned
// pass ends, and b is looked at and round in one visit of the coverage tail. Without the miss, b
// is the plan's next stop, from its waypoint only.
TEST(SearchCoverageTest, ANeighbourMissedWhereRememberedSendsItsShareToTheLookRounds) {
  const auto second_visit = [](bool keyboard_missed) {
    ByProbability planner;
    SearchPolicy policy = CoveringSearch(
        SearchConfig{}, {{"keyboard", "a", 0.6}, {"hose", "b", 0.2}, {"rake", "c", 0.2}}, &planner);
    EXPECT_TRUE(policy.Begin("start").ok());
    absl::StatusOr<std::optional<Visit>> first = policy.Next("start");
    EXPECT_TRUE(first.ok() && first->has_value());
    EXPECT_EQ((*first)->waypoint_id, "a");
    if (keyboard_missed) policy.NeighboursMissing("a", 1.0);
    EXPECT_TRUE(policy.SearchedInVain(**first).ok());
    absl::StatusOr<std::optional<Visit>> second = policy.Next("a");
    EXPECT_TRUE(second.ok() && second->has_value());
    return **second;
  };
  const Visit missed = second_visit(true);
  EXPECT_EQ(missed.waypoint_id, "b");
  EXPECT_TRUE(missed.coverage_tail && missed.from_waypoint && missed.look_around);
  const Visit planned = second_visit(false);
  EXPECT_EQ(planned.waypoint_id, "b");
  EXPECT_FALSE(planned.coverage_tail || planned.look_around);
  // A search that covers only the remembered places has no look rounds to send it to.
  ByProbability planner;
  SearchConfig remembered_only;
  remembered_only.coverage = Coverage::kRememberedPlaces;
  SearchPolicy policy = CoveringSearch(
      remembered_only, {{"keyboard", "a", 0.6}, {"hose", "b", 0.2}, {"rake", "c", 0.2}}, &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  absl::StatusOr<std::optional<Visit>> first = policy.Next("start");
  ASSERT_TRUE(first.ok() && first->has_value());
  policy.NeighboursMissing("a", 1.0);
  ASSERT_TRUE(policy.SearchedInVain(**first).ok());
  absl::StatusOr<std::optional<Visit>> second = policy.Next("a");
  ASSERT_TRUE(second.ok() && second->has_value());
  EXPECT_FALSE((*second)->coverage_tail || (*second)->look_around);
}

TEST(SearchCoverageTest, TheTailWeighsSideViewsAgainstFirstLooksByGainPerSecond) {
  ByProbability planner;
  SearchConfig config;
  config.side_views = SideViews::kSecondPass;
  config.planned_mass = 0.5;  // the plan ends after a
  config.coverage = Coverage::kRememberedPlaces;
  SearchPolicy policy = CoveringSearch(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  std::vector<Visit> visits;
  // After a (0.5, searched in vain: 0.05 left there), b's first look (0.3, 10 m + 10 s) pays more
  // per second than a's side views (0.05, 14.5 s), and c's (0.2) too; then the side views, a's
  // first (b's and c's hold 0.03 and 0.02 at the same price).
  EXPECT_THAT(SearchInVain(policy, &visits), ElementsAre("a", "b", "c", "a", "b", "c"));
  EXPECT_TRUE(visits[1].coverage_tail && visits[1].from_waypoint && !visits[1].side_views);
  EXPECT_TRUE(visits[3].side_views && !visits[3].from_waypoint && visits[3].second_pass);
  // Remembered places only: nothing is looked around.
  for (const Visit& v : visits) EXPECT_FALSE(v.look_around);
  EXPECT_EQ(policy.ending(), Ending::kCoverageComplete);
}

TEST(SearchCoverageTest, BudgetsAndAnExplicitStopMassEndItWithThePlacesLeftListed) {
  ByProbability planner;
  SearchConfig config;
  config.stop_mass = 0.5;  // the request's explicit budget
  config.side_views = SideViews::kNever;
  SearchPolicy gives_up = CoveringSearch(config, Candidates(), &planner);
  ASSERT_TRUE(gives_up.Begin("start").ok());
  EXPECT_THAT(SearchInVain(gives_up), ElementsAre("a"));
  EXPECT_EQ(gives_up.ending(), Ending::kGaveUp);
  EXPECT_THAT(gives_up.Unsearched(), ElementsAre("start", "b", "c", "d", "e"));

  ByProbability budget_planner;
  SearchPolicy budget = CoveringSearch(SearchConfig(), Candidates(), &budget_planner);
  ASSERT_TRUE(budget.Begin("start").ok());
  absl::StatusOr<std::optional<Visit>> first = budget.Next("start");
  ASSERT_TRUE(first.ok() && first->has_value());
  ASSERT_TRUE(budget.SearchedInVain(**first).ok());
  budget.EndOnBudget();
  absl::StatusOr<std::optional<Visit>> none = budget.Next("a");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  EXPECT_EQ(budget.ending(), Ending::kBudget);
  EXPECT_STREQ(EndingName(budget.ending()), "budget spent");
  EXPECT_THAT(budget.Unsearched(), ElementsAre("start", "b", "c", "d", "e"));
}

TEST(SearchCoverageTest, APlaceThatCouldNotBeReachedStaysUnsearched) {
  ByProbability planner;
  SearchConfig config;
  config.side_views = SideViews::kNever;
  SearchPolicy policy = CoveringSearch(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  std::string here = "start";
  for (;;) {
    absl::StatusOr<std::optional<Visit>> next = policy.Next(here);
    ASSERT_TRUE(next.ok());
    if (!next->has_value()) break;
    // d cannot be reached: no SearchedInVain for it (in the planned pass or the tail).
    if ((*next)->waypoint_id == "d") continue;
    here = (*next)->waypoint_id;
    ASSERT_TRUE(policy.SearchedInVain(**next).ok());
  }
  EXPECT_EQ(policy.ending(), Ending::kCoverageComplete);
  EXPECT_THAT(policy.Unsearched(), ElementsAre("d"));
}

TEST(SearchCoverageTest, AheadListsEveryPlaceLeftWhenCovering) {
  ByProbability planner;
  SearchConfig config;
  config.side_views = SideViews::kNever;
  SearchPolicy policy = CoveringSearch(config, Candidates(), &planner);
  ASSERT_TRUE(policy.Begin("start").ok());
  std::vector<StopAhead> ahead = policy.Ahead(false);
  // The three stops, then a look round each of the six waypoints (the stops' priced as the look
  // round alone: their objects were looked at).
  ASSERT_EQ(ahead.size(), 9u);
  EXPECT_DOUBLE_EQ(ahead[3].look_seconds, 4 + 6.0 * 28 / 8);  // 6 + 6 + 8 + 8 views
  EXPECT_EQ(ahead[0].waypoint_id, "a");
  // A tenth of the mass lies by no remembered object, a sixth of it round each waypoint.
  EXPECT_NEAR(ahead[0].probability, 0.5 * 0.9, 1e-12);
  EXPECT_NEAR(ahead[3].probability, 0.1 / 6, 1e-12);
  double total = 0;
  for (const StopAhead& stop : ahead) total += stop.probability;
  EXPECT_NEAR(total, 1.0, 1e-12);
  std::vector<std::string> visited = SearchInVain(policy);
  std::vector<std::string> listed;
  for (const StopAhead& stop : ahead) listed.push_back(stop.waypoint_id);
  EXPECT_EQ(listed, visited);
}

TEST(SearchConfigTest, ValidatesAndParsesCoverage) {
  EXPECT_EQ(*ParseCoverage("remembered_places"), Coverage::kRememberedPlaces);
  EXPECT_EQ(*ParseCoverage("every_waypoint"), Coverage::kEveryWaypoint);
  EXPECT_EQ(ParseCoverage("most").status().code(), absl::StatusCode::kInvalidArgument);
  SearchConfig bad;
  bad.planned_mass = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = SearchConfig();
  bad.unremembered_mass = 1;
  EXPECT_FALSE(bad.Validate().ok());
}

// NOT_FOUND rests on searched places only: a blind or immobile robot fails with the cause.
TEST(JudgeEndTest, CoverageOfSearchedPlacesIsNotFound) {
  SearchEvidence evidence;
  for (int i = 0; i < 5; ++i) evidence.Searched("w" + std::to_string(i), /*some_views_lost=*/i == 2);
  EXPECT_TRUE(JudgeEnd(Ending::kCoverageComplete, evidence).not_found);
  EXPECT_EQ(evidence.partly_searched(), 1);
  EXPECT_EQ(evidence.Causes(), "");
}

TEST(JudgeEndTest, APlaceNeverReachedLeavesTheCoverageUnmet) {
  SearchEvidence evidence;
  evidence.Searched("w1", false);
  evidence.NotSearched("w2", Unsearched::kNotReached);
  evidence.Searched("w3", false);
  evidence.NotSearched("w2", Unsearched::kNotReached);  // tried again: one place all the same
  const EndVerdict verdict = JudgeEnd(Ending::kCoverageComplete, evidence);
  EXPECT_FALSE(verdict.not_found);
  EXPECT_EQ(verdict.cause, "navigation failed at 1 of 3 places");
  EXPECT_EQ(verdict.failure_reason, "navigation failed");
  EXPECT_FALSE(JudgeEnd(Ending::kStopLimit, evidence).not_found);
  EXPECT_FALSE(JudgeEnd(Ending::kExhausted, evidence).not_found);
  // The give-up mass counts searched places only: they met it. A budget was spent searching.
  EXPECT_TRUE(JudgeEnd(Ending::kGaveUp, evidence).not_found);
  EXPECT_TRUE(JudgeEnd(Ending::kBudget, evidence).not_found);
  // Reached at last: then the coverage holds.
  evidence.Searched("w2", false);
  EXPECT_TRUE(JudgeEnd(Ending::kCoverageComplete, evidence).not_found);
  evidence.NotSearched("w2", Unsearched::kNoImage);  // a place searched stays searched
  EXPECT_TRUE(JudgeEnd(Ending::kCoverageComplete, evidence).not_found);
}

TEST(JudgeEndTest, ABlindRobotFailsWithTheCameraAsTheMainCause) {
  SearchEvidence evidence;
  evidence.NotSearched("w1", Unsearched::kNoImage);
  evidence.NotSearched("w2", Unsearched::kNotReached);
  evidence.NotSearched("w3", Unsearched::kNoImage);
  EXPECT_EQ(evidence.not_searched_in_a_row(), 1);  // the cause changed each time
  evidence.NotSearched("w4", Unsearched::kNoImage);
  EXPECT_EQ(evidence.not_searched_in_a_row(), 2);
  EXPECT_EQ(evidence.last_reason(), Unsearched::kNoImage);
  for (Ending ending : {Ending::kCoverageComplete, Ending::kBudget}) {
    const EndVerdict verdict = JudgeEnd(ending, evidence);
    EXPECT_FALSE(verdict.not_found) << EndingName(ending);
    EXPECT_EQ(verdict.failure_reason, "camera unavailable");
    EXPECT_EQ(verdict.cause,
              "camera unavailable at 3 of 4 places; navigation failed at 1 of 4 places");
  }
  evidence.Searched("w5", false);
  EXPECT_EQ(evidence.not_searched_in_a_row(), 0);
}

TEST(JudgeEndTest, ABudgetSpentBeforeAnyPlaceIsTriedIsNotFoundWithinTheBudget) {
  EXPECT_TRUE(JudgeEnd(Ending::kBudget, SearchEvidence()).not_found);
  // Nothing to search and nothing tried: the coverage holds.
  EXPECT_TRUE(JudgeEnd(Ending::kCoverageComplete, SearchEvidence()).not_found);
}

}  // namespace
}  // namespace losae::search
