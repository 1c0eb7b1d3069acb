// The search session's parts on their own: the spec's conversions and validation, the look plan
// (which views, where the side views stand, what a scan costs), the belief builder and the
// distance oracle. Pure: no gRPC, no robot.
#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "common/search/belief.h"
#include "common/search/distance_oracle.h"
#include "common/search/look_plan.h"
#include "common/search/search_spec.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::search {
namespace {

using ::testing::ElementsAre;
using ::testing::Pair;

TEST(SearchSpecTest, ThePolicyAndItsCostsComeFromOneSpec) {
  SearchSpec spec;
  spec.stop_mass = 0.8;
  spec.replan = true;
  spec.time.miss_rate = 0.25;
  spec.side_views = SideViews::kEveryStop;
  const SearchConfig policy = spec.Policy();
  EXPECT_DOUBLE_EQ(policy.stop_mass, 0.8);
  EXPECT_TRUE(policy.replan);
  EXPECT_DOUBLE_EQ(policy.miss_rate, 0.25);
  EXPECT_EQ(policy.side_views, SideViews::kEveryStop);
  const SearchCosts costs =
      spec.Costs([](const std::string&, const std::string&) { return 5.0; }, {{"a", 2}});
  EXPECT_DOUBLE_EQ(costs.ScanSeconds("a"), 4 + 2 * 6);
  EXPECT_DOUBLE_EQ(costs.ScanSeconds("elsewhere"), 4);
  EXPECT_DOUBLE_EQ(costs.WalkSeconds("a", "b"), 5);
  // Without a side-view distance there are no side views, whatever was asked.
  spec.looks.side_view_distance_m = 0;
  EXPECT_EQ(spec.Policy().side_views, SideViews::kNever);
}

TEST(SearchSpecTest, ValidatesEachPart) {
  EXPECT_TRUE(SearchSpec().Validate().ok());
  SearchSpec spec;
  spec.stop_mass = 1.5;
  EXPECT_FALSE(spec.Validate().ok());
  spec = {};
  spec.time.walk_speed_mps = 0;
  EXPECT_FALSE(spec.Validate().ok());
  spec = {};
  spec.looks.aim_heights_m = {0.9, 0.2};
  EXPECT_THAT(std::string(spec.Validate().message()), ::testing::HasSubstr("ascending"));
  spec = {};
  spec.looks.parallax_m = 0.8;
  EXPECT_FALSE(spec.Validate().ok());
}

TEST(LookPlanTest, ALowObjectIsLookedAtAtEachHeightThenFromBesideAtItsOwn) {
  const LookGeometry geometry;  // yaws 0, ±0.4; heights 0.2, 0.9; parallax 0.5 m at 1.2 m
  const std::vector<Look> looks = PlanLooks(geometry, {2, 1, 0.3});
  ASSERT_EQ(looks.size(), 2u * 3 + 2);
  EXPECT_DOUBLE_EQ(looks[0].aim.z, 0.2);
  EXPECT_DOUBLE_EQ(looks[1].yaw_offset, -0.4);
  EXPECT_DOUBLE_EQ(looks[3].aim.z, 0.9);
  // The parallax looks aim at the height nearest the object's (0.2 for 0.3 m), the hand aside.
  EXPECT_DOUBLE_EQ(looks[6].aim.z, 0.2);
  EXPECT_DOUBLE_EQ(looks[6].sideways_m, 0.5);
  EXPECT_DOUBLE_EQ(looks[7].sideways_m, -0.5);
  ASSERT_TRUE(looks[7].hand_height_m.has_value());
  EXPECT_DOUBLE_EQ(*looks[7].hand_height_m, 1.2);
  // A high object is looked at at the ground under it and at itself; no parallax without its
  // distance.
  LookGeometry flat = geometry;
  flat.parallax_m = 0;
  const std::vector<Look> high = PlanLooks(flat, {2, 1, 1.4});
  ASSERT_EQ(high.size(), 2u * 3);
  EXPECT_DOUBLE_EQ(high[0].aim.z, 0.2);
  EXPECT_DOUBLE_EQ(high[3].aim.z, 1.4);
  EXPECT_FALSE(high[3].hand_height_m.has_value());
  // With parallax, its parallax views aim at itself.
  const std::vector<Look> high_parallax = PlanLooks(geometry, {2, 1, 1.4});
  ASSERT_EQ(high_parallax.size(), 2u * 3 + 2);
  EXPECT_DOUBLE_EQ(high_parallax[6].aim.z, 1.4);
}


TEST(LookPlanTest, SideViewpointsGoRoundFromTheLineOfSight) {
  LookGeometry geometry;
  geometry.side_view_distance_m = 1.0;
  geometry.side_view_angle = M_PI / 2;
  // Seen from the east: the viewpoints are north and south of the object.
  const std::vector<geometry::Vec3> points = SideViewpoints(geometry, {0, 0, 0.5}, {3, 0, 0});
  ASSERT_EQ(points.size(), 2u);
  EXPECT_NEAR(points[0].x, 0, 1e-9);
  EXPECT_NEAR(points[0].y, 1, 1e-9);
  EXPECT_NEAR(points[1].y, -1, 1e-9);
  geometry.side_view_distance_m = 0;
  EXPECT_TRUE(SideViewpoints(geometry, {0, 0, 0}, {3, 0, 0}).empty());
}

TEST(LookPlanTest, WalksNearOnlyBeyondWithin) {
  LookGeometry geometry;
  EXPECT_FALSE(WalkNearFirst(geometry, {5, 0, 0}, {0, 0, 0}));  // within_m 0: from the waypoint
  geometry.within_m = 0.8;
  EXPECT_TRUE(WalkNearFirst(geometry, {5, 0, 0}, {0, 0, 0}));
  EXPECT_FALSE(WalkNearFirst(geometry, {0.5, 0, 0}, {0, 0, 0}));
}

TEST(LookPlanTest, TheScanAndItsSideViewsArePricedByTheTimeModel) {
  TimeModel time;  // 1 m/s, 4 s a stop, 6 s an object
  EXPECT_DOUBLE_EQ(ScanSeconds(time, 0), 4);
  EXPECT_DOUBLE_EQ(ScanSeconds(time, 3), 22);
  LookGeometry geometry;
  geometry.side_view_distance_m = 1.0;
  geometry.side_view_angle = M_PI / 6;  // out 1 m, across 2 sin 30° = 1 m
  EXPECT_NEAR(SideViewSeconds(time, geometry, 2), 2 * (2.0 + 12), 1e-9);
}

TEST(LookPlanTest, ALookRoundIsANearGroundRingThenOneAtEachHeightFartherOut) {
  // 6 views each at the ground, near 1 m and 2 m out at 0.2; 8 each 2 m out at 0.9 and the
  // shelf's 1.7 m.
  const LookGeometry geometry;
  const std::vector<Look> looks = PlanLookAround(geometry, {10, 5, 0});
  ASSERT_EQ(looks.size(), 28u);
  EXPECT_NEAR(looks[0].aim.x, 11, 1e-12);  // along +x, 1 m out, at the ground aim
  EXPECT_NEAR(looks[0].aim.y, 5, 1e-12);
  EXPECT_DOUBLE_EQ(looks[0].aim.z, 0.2);
  EXPECT_NEAR(looks[3].aim.x, 9, 1e-12);  // the opposite heading
  EXPECT_NEAR(looks[6].aim.x, 12, 1e-12);
  EXPECT_DOUBLE_EQ(looks[11].aim.z, 0.2);
  EXPECT_DOUBLE_EQ(looks[12].aim.z, 0.9);
  EXPECT_NEAR(std::hypot(looks[13].aim.x - 10, looks[13].aim.y - 5), 2, 1e-12);
  EXPECT_NEAR(std::atan2(looks[13].aim.y - 5, looks[13].aim.x - 10), M_PI / 4, 1e-12);
  EXPECT_DOUBLE_EQ(looks[19].aim.z, 0.9);
  EXPECT_DOUBLE_EQ(looks[20].aim.z, 1.7);
  EXPECT_NEAR(looks[24].aim.x, 8, 1e-12);  // the shelf ring's opposite heading
  // Priced per view as an object's looks are (8 views for 6 s).
  EXPECT_DOUBLE_EQ(LookAroundSeconds(TimeModel(), geometry), 4 + 6.0 * 28 / 8);
  LookGeometry no_near = geometry;
  no_near.look_around_near_m = 0;
  EXPECT_EQ(PlanLookAround(no_near, {0, 0, 0}).size(), 22u);
  LookGeometry no_shelf = geometry;
  no_shelf.look_around_shelf_m = 0;
  EXPECT_EQ(PlanLookAround(no_shelf, {0, 0, 0}).size(), 20u);
  LookGeometry six = geometry;
  six.look_around_raised_headings = 6;
  EXPECT_EQ(PlanLookAround(six, {0, 0, 0}).size(), 24u);
  LookGeometry bad = geometry;
  bad.look_around_near_m = 3;  // beyond the far rings
  EXPECT_FALSE(bad.Validate().ok());
  bad = geometry;
  bad.look_around_headings = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = geometry;
  bad.look_around_raised_headings = 37;
  EXPECT_FALSE(bad.Validate().ok());
}

// Whether a map point is inside the hand camera's image (640×480, fx = fy = 552: the
// simulator's) for `look` taken with the hand `hand_height` above `standing`: the plan's own
// reckoning is by headings and pitches, this is the pinhole.
bool InImage(const Look& look, const geometry::Vec3& standing, double hand_height,
             const geometry::Vec3& point) {
  const geometry::Vec3 hand = {standing.x, standing.y, look.hand_height_m.value_or(hand_height)};
  const double yaw = std::atan2(look.aim.y - hand.y, look.aim.x - hand.x) + look.yaw_offset;
  const double pitch =
      std::atan2(hand.z - look.aim.z, std::hypot(look.aim.x - hand.x, look.aim.y - hand.y));
  const geometry::Vec3 forward = {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                                  -std::sin(pitch)};
  const geometry::Vec3 right = {std::sin(yaw), -std::cos(yaw), 0};
  const geometry::Vec3 down = {forward.y * right.z - forward.z * right.y,
                               forward.z * right.x - forward.x * right.z,
                               forward.x * right.y - forward.y * right.x};
  const geometry::Vec3 v = {point.x - hand.x, point.y - hand.y, point.z - hand.z};
  const double depth = v.x * forward.x + v.y * forward.y + v.z * forward.z;
  if (depth <= 0) return false;
  const double u = 552 * (v.x * right.x + v.y * right.y + v.z * right.z) / depth;
  const double w = 552 * (v.x * down.x + v.y * down.y + v.z * down.z) / depth;
  return std::abs(u) <= 320 && std::abs(w) <= 240;
}

TEST(LookPlanTest, WhatLiesUnderAndByAHighObjectIsInSomeView) {
  // A farm's misses before: a saddle on the ground under a bridle hung 1.5 m up, 2.4 m from the
  // waypoint; fertilizer on the ground 0.44 m from a plant pot on a 1.2 m shelf 2.8 m off.
  const LookGeometry geometry;
  const geometry::Vec3 standing = {10, 5, 0};
  const auto seen = [&](const geometry::Vec3& object, const geometry::Vec3& p) {
    for (const Look& look : PlanLooks(geometry, object)) {
      if (look.sideways_m == 0 && InImage(look, standing, geometry.hand_height_m, p)) return true;
    }
    return false;
  };
  const geometry::Vec3 bridle = {7.59, 4.70, 1.5}, pot = {8.29, 7.22, 1.2};
  EXPECT_TRUE(seen(bridle, {7.59, 4.73, 0.05}));
  EXPECT_TRUE(seen(pot, {7.93, 6.97, 0.05}));
  // Ground and shelf round either, within 0.6 m of it, from where the robot stands.
  for (const geometry::Vec3& object : {bridle, pot}) {
    for (double r = 0; r <= 0.6; r += 0.1) {
      for (double a = 0; a < 2 * M_PI; a += 0.2) {
        for (double z : {0.05, object.z + 0.05}) {
          const geometry::Vec3 p = {object.x + r * std::cos(a), object.y + r * std::sin(a), z};
          EXPECT_TRUE(seen(object, p)) << p.x << ", " << p.y << ", " << p.z;
        }
      }
    }
  }
}

TEST(LookPlanTest, AnObjectNearTheRobotGetsAViewOfTheShelfAboveIt) {
  // Twine on a shelf 0.58 m above a hay bale 0.8 m up, 0.77 m from where the robot stands: above
  // every view aimed at the bale; the view above holds it.
  const LookGeometry geometry;
  const geometry::Vec3 standing = {0, 0, 0};
  const geometry::Vec3 bale = {0.77, 0, 0.8};
  const std::vector<Look> near = PlanLooks(geometry, bale, standing);
  const std::vector<Look> plain = PlanLooks(geometry, bale);
  ASSERT_EQ(near.size(), plain.size() + 1);
  const auto holds = [&](const std::vector<Look>& looks, const geometry::Vec3& p) {
    for (const Look& look : looks) {
      if (look.sideways_m == 0 &&
          InImage(look, standing, geometry.hand_height_m, p))
        return true;
    }
    return false;
  };
  const geometry::Vec3 twine = {0.82, -0.14, 0.8 + 0.58 + 0.15};
  EXPECT_FALSE(holds(plain, twine));
  EXPECT_TRUE(holds(near, twine));
  // From 3 m the bale's own views hold its shelf: no view more.
  EXPECT_EQ(PlanLooks(geometry, {3, 0, 0.8}, standing).size(), plain.size());
  // Nor for a thing on the ground by the robot, whose views reach 0.6 m above it.
  EXPECT_EQ(PlanLooks(geometry, {0.8, 0, 0}, standing).size(), plain.size());
  LookGeometry none = geometry;
  none.above_m = 0;
  EXPECT_EQ(PlanLooks(none, bale, standing).size(), plain.size());
  none.above_m = -1;
  EXPECT_FALSE(none.Validate().ok());
}

TEST(LookPlanTest, ALookRoundHoldsAShelfAtTheRobotsSide) {
  // A farm's exploration missed objects 1.2-1.5 m up within 0.85 m of their waypoints: the
  // ground and table rings stop below them. The marker (0.2 m, in the middle of a 0.3 m box's
  // side) of each box on a shelf 0.6-1.0 m off, at any bearing, is whole in some view of the look
  // round; without the shelf ring, mostly not.
  const LookGeometry geometry;
  LookGeometry no_shelf = geometry;
  no_shelf.look_around_shelf_m = 0;
  const geometry::Vec3 standing = {10, 5, 0};
  const auto whole_in_some_view = [&](const LookGeometry& g, const geometry::Vec3& box) {
    for (const Look& look : PlanLookAround(g, standing)) {
      bool whole = true;
      for (double dz : {0.05, 0.25})
        whole &= InImage(look, standing, g.hand_height_m, {box.x, box.y, box.z + dz});
      if (whole) return true;
    }
    return false;
  };
  int missed_without = 0;
  for (double z : {1.2, 1.5}) {
    for (double r = 0.6; r <= 1.0; r += 0.1) {
      for (double a = 0; a < 2 * M_PI; a += 0.1) {
        const geometry::Vec3 box = {standing.x + r * std::cos(a), standing.y + r * std::sin(a), z};
        EXPECT_TRUE(whole_in_some_view(geometry, box)) << r << " m at " << a << ", " << z << " up";
        missed_without += !whole_in_some_view(no_shelf, box);
      }
    }
  }
  EXPECT_GT(missed_without, 100);
}

TEST(LookPlanTest, TheNearGroundRoundACloseObjectIsLookedAtWhereItsViewsLeaveItOut) {
  const LookGeometry geometry;  // views ±0.4 rad round each object, ±0.45 wide; 1.2 m round it
  const geometry::Vec3 standing = {10, 5, 0};
  // An unseen farm's stop: shears 1.3 m off, a scale 0.9 m off the other way, a basket beyond
  // it; gloves lay on the ground 0.7 m from the robot, 60° off every view of the shears.
  const std::vector<geometry::Vec3> objects = {
      {10.65, 6.1, 0}, {9.93, 4.11, 0}, {10.03, 3.37, 0}};
  const geometry::Vec3 gloves = {10.73, 4.96, 0};
  // What the stop's views are, the objects' own and the near ground's.
  const auto every_view = [&](const std::vector<geometry::Vec3>& at, std::vector<Look> near) {
    for (const geometry::Vec3& object : at) {
      for (const Look& look : PlanLooks(geometry, object)) {
        if (look.sideways_m == 0) near.push_back(look);
      }
    }
    return near;
  };
  const auto seen = [&](const std::vector<Look>& views, const geometry::Vec3& p) {
    for (const Look& look : views) {
      if (InImage(look, standing, geometry.hand_height_m, p)) return true;
    }
    return false;
  };
  const std::vector<Look> near = PlanNeighbourhoodLooks(geometry, standing, objects);
  ASSERT_FALSE(near.empty());
  EXPECT_FALSE(seen(every_view(objects, {}), gloves));
  EXPECT_TRUE(seen(near, gloves));
  for (const Look& look : near) {
    EXPECT_NEAR(std::hypot(look.aim.x - standing.x, look.aim.y - standing.y), 1.0, 1e-9);
    EXPECT_DOUBLE_EQ(look.aim.z, 0.2);  // the ground aim
  }
  // A funnel dropped 0.63 m from the robot, on the heading of a fuel can 1.77 m off: along the
  // can's own heading, but below every view aimed at the can (an unseen farm's miss).
  const std::vector<geometry::Vec3> can = {{10.39, 3.27, 0}};
  const geometry::Vec3 funnel = {10.16, 4.39, 0};
  EXPECT_FALSE(seen(every_view(can, {}), funnel));
  EXPECT_TRUE(seen(PlanNeighbourhoodLooks(geometry, standing, can), funnel));
  // Every piece of ground within 1.2 m of an object and 0.5 m or more from the robot is in the
  // image of some view of the stop.
  for (const std::vector<geometry::Vec3>& at : {objects, can}) {
    const std::vector<Look> views = every_view(at, PlanNeighbourhoodLooks(geometry, standing, at));
    int sampled = 0;
    for (const geometry::Vec3& object : at) {
      for (double r = 0; r <= 1.2; r += 0.1) {
        for (double a = 0; a < 2 * M_PI; a += 0.1) {
          const geometry::Vec3 ground = {object.x + r * std::cos(a), object.y + r * std::sin(a), 0};
          if (std::hypot(ground.x - standing.x, ground.y - standing.y) < 0.5) continue;
          ++sampled;
          EXPECT_TRUE(seen(views, ground)) << ground.x << ", " << ground.y;
        }
      }
    }
    EXPECT_GT(sampled, 500);
  }
  // What lies 1.2 m round an object 4 m off is inside its own views: nothing more to look at.
  EXPECT_TRUE(PlanNeighbourhoodLooks(geometry, standing, {{14, 5, 0}}).empty());
  LookGeometry off = geometry;
  off.neighbourhood_m = 0;
  EXPECT_TRUE(PlanNeighbourhoodLooks(off, standing, objects).empty());
  off = geometry;
  off.view_half_angle = 0;
  EXPECT_FALSE(off.Validate().ok());
  off = geometry;
  off.view_half_angle_vertical = 1.5;
  EXPECT_FALSE(off.Validate().ok());
}

TEST(LookPlanTest, ObjectsAreFacedInTheOrderThatTurnsTheBodyLeast) {
  const geometry::Vec3 standing = {10, 5, 0};
  // Bearings 170°, 10°, -60° and 100° from a body facing +x (0°).
  std::vector<geometry::Vec3> objects;
  for (double degrees : {170.0, 10.0, -60.0, 100.0}) {
    const double a = degrees * M_PI / 180;
    objects.push_back({standing.x + 2 * std::cos(a), standing.y + 2 * std::sin(a), 0});
  }
  // 10°, -60°, on past 180° to 170°, back to 100°: 10 + 70 + 130 + 70 = 280° in all; 10°, 100°,
  // 170°, -60° turns 10 + 90 + 70 + 130 = 300°, and -60° first 60 + 70 + 90 + 70 = 290°.
  EXPECT_THAT(FacingOrder(objects, standing, 0), ::testing::ElementsAre(1, 2, 0, 3));
  // Facing -90°, the nearest is first and the sweep goes up from it.
  EXPECT_THAT(FacingOrder(objects, standing, -M_PI / 2), ::testing::ElementsAre(2, 1, 3, 0));
  // Past the exact search's bound each next is the nearest by bearing.
  std::vector<geometry::Vec3> many;
  for (size_t k = 0; k <= kFacingOrderExactUpTo; ++k) {
    const double a = -0.3 * static_cast<double>(k);  // 0, -0.3, -0.6, ... clockwise
    many.push_back({standing.x + std::cos(a), standing.y + std::sin(a), 0});
  }
  std::vector<size_t> clockwise(many.size());
  std::iota(clockwise.begin(), clockwise.end(), 0);
  EXPECT_EQ(FacingOrder(many, standing, 0.1), clockwise);
  EXPECT_TRUE(FacingOrder({}, standing, 0).empty());
}

TEST(LookPlanTest, WhatARememberedObjectHidesFromTheWaypointIsReckonedFromItsBoxes) {
  const LookGeometry geometry;  // things 0.3-0.6 m round an object; boxes 0.3 m; the hand 1.5 m up
  // A stop of a farm never tuned on: apples 0.39 m behind a basket on a table, 1.6 m from the
  // waypoint, a wheelbarrow 1.3 m the other way; every view from the waypoint missed them.
  const geometry::Vec3 standing = {114.96, -8.52, 0};
  const geometry::Vec3 basket = {114.41, -7.02, 0.8}, wheelbarrow = {114.56, -9.82, 0.8};
  const double behind_basket = HiddenShare(geometry, standing, basket, {basket, wheelbarrow});
  // The shadow it casts at its own height is narrow (the hand's parallax views see round it);
  // beside it, in front of it and on the ground below, things are in view.
  EXPECT_GT(behind_basket, 0.05);
  EXPECT_LT(behind_basket, 0.2);
  // Without the parallax views more of it is hidden; without a neighbourhood, nothing is.
  LookGeometry straight = geometry;
  straight.parallax_m = 0;
  EXPECT_GT(HiddenShare(straight, standing, basket, {basket, wheelbarrow}), behind_basket);
  LookGeometry none = geometry;
  none.put_by_far_m = 0;
  EXPECT_EQ(HiddenShare(none, standing, basket, {basket, wheelbarrow}), 0);
  // Something on the ground near the robot is looked down on: little hides behind it.
  const geometry::Vec3 low = {115.66, -8.52, 0};
  EXPECT_LT(HiddenShare(geometry, standing, low, {low}), behind_basket / 2);

  // Per stop, each object with what it hides, the others in the way; a waypoint without a
  // position has none (its stop is weighed whole).
  const std::map<std::string, std::vector<StopObject>> stops = StopObjects(
      geometry, {{"s19", standing}},
      {{"basket", "s19", basket, 0.3}, {"wheelbarrow", "s19", wheelbarrow, 0.0},
       {"rake", "elsewhere", {0, 0, 0}, 0.5}});
  ASSERT_EQ(stops.count("s19"), 1u);
  EXPECT_EQ(stops.count("elsewhere"), 0u);
  ASSERT_EQ(stops.at("s19").size(), 2u);
  EXPECT_EQ(stops.at("s19")[0].label, "basket");
  EXPECT_EQ(stops.at("s19")[0].probability, 0.3);
  EXPECT_NEAR(stops.at("s19")[0].hidden, behind_basket, 1e-12);
  EXPECT_EQ(stops.at("s19")[1].label, "wheelbarrow");
  EXPECT_TRUE(none.Validate().ok());
  none.put_by_far_m = 0.5;
  none.put_by_near_m = 0.7;
  EXPECT_FALSE(none.Validate().ok());  // near beyond far
}

TEST(BeliefTest, ALabelsProbabilityIsSharedAmongItsInstances) {
  const std::vector<Remembered> objects = {{"bucket", "w1"}, {"hose", "w1"}, {"bucket", "w2"}};
  EXPECT_THAT(DistinctLabels(objects), ElementsAre("bucket", "hose"));
  const std::vector<Candidate> shares =
      ShareByInstance(objects, {{"bucket", 0.6}, {"hose", 0.4}}, 0.5);
  ASSERT_EQ(shares.size(), 3u);
  EXPECT_DOUBLE_EQ(shares[0].probability, 0.15);
  EXPECT_DOUBLE_EQ(shares[1].probability, 0.2);
  EXPECT_DOUBLE_EQ(shares[2].probability, 0.15);
  EXPECT_EQ(shares[2].waypoint_id, "w2");
  // A label reasoning did not score has none.
  EXPECT_DOUBLE_EQ(ShareByInstance(objects, {{"hose", 1.0}})[0].probability, 0);
  EXPECT_THAT(ObjectsAt(objects), ElementsAre(Pair("w1", 2), Pair("w2", 1)));
}

TEST(BeliefTest, TheReferencesShareThePlannerButNotTheProbabilities) {
  const std::vector<Remembered> objects = {{"bucket", "w1"}, {"hose", "w1"}, {"rake", "w2"}};
  // Uniform: each stop half, split among its objects.
  const std::vector<Candidate> uniform =
      BuildBelief(BeliefSource::kUniform, objects, {}, "drill", "w3");
  EXPECT_DOUBLE_EQ(uniform[0].probability, 0.25);
  EXPECT_DOUBLE_EQ(uniform[2].probability, 0.5);
  // Oracle: everything on the target's waypoint, a place of its own where nothing was seen.
  const std::vector<Candidate> oracle =
      BuildBelief(BeliefSource::kOracle, objects, {}, "drill", "w3");
  ASSERT_EQ(oracle.size(), 4u);
  EXPECT_DOUBLE_EQ(oracle[0].probability, 0);
  EXPECT_EQ(oracle[3].waypoint_id, "w3");
  EXPECT_DOUBLE_EQ(oracle[3].probability, 1);
  EXPECT_EQ(BuildBelief(BeliefSource::kOracle, objects, {}, "drill", "w2").size(), 3u);
}

TEST(BeliefTest, AnOldOrMissedNeighbourWeighsLessAndWhatItLosesIsSaid) {
  const MemoryTrust trust;  // halved per 168 h unseen, per miss
  EXPECT_DOUBLE_EQ(TrustOf(trust, 0, 0), 1.0);
  EXPECT_NEAR(TrustOf(trust, 168, 0), 0.5, 1e-12);
  EXPECT_NEAR(TrustOf(trust, 0, 1), 0.5, 1e-12);
  EXPECT_NEAR(TrustOf(trust, 336, 1), 0.125, 1e-12);
  EXPECT_DOUBLE_EQ(TrustOf(trust, -5, 0), 1.0);  // a clock stepped back: not more than sure
  std::vector<Candidate> shares = {{"bucket", "w1", 0.5}, {"hose", "w2", 0.3}, {"rake", "w3", 0.2}};
  // The bucket missed once, the rake fresh, the hose a week old.
  const double doubted = WeighByTrust({0.5, 0.5, 1.0}, &shares);
  EXPECT_DOUBLE_EQ(shares[0].probability, 0.25);
  EXPECT_DOUBLE_EQ(shares[1].probability, 0.15);
  EXPECT_DOUBLE_EQ(shares[2].probability, 0.2);
  EXPECT_NEAR(doubted, 0.4, 1e-12);
  std::vector<Candidate> none = {{"bucket", "w1", 0.0}};
  EXPECT_DOUBLE_EQ(WeighByTrust({0.5}, &none), 0.0);
  MemoryTrust bad;
  bad.kept_per_miss = 1.5;
  EXPECT_FALSE(bad.Validate().ok());
  bad = {};
  bad.half_life_hours = 0;
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(BeliefTest, RoomSearchTakesEachWaypointsMostSimilarLabel) {
  const std::vector<Remembered> objects = {{"bucket", "w1"}, {"hose", "w1"}, {"rake", "w2"}};
  EXPECT_THAT(BestSimilarityByWaypoint(objects, {{"bucket", 0.2}, {"hose", 0.7}}),
              ElementsAre(Pair("w1", 0.7), Pair("w2", 0.0)));
}

TEST(DistanceOracleTest, GeodesicDistancesAndRoutesWithUnknownsAtZero) {
  absl::StatusOr<world::WaypointGraph> graph = world::WaypointGraph::Create(
      {{"a", 0, 0}, {"b", 3, 0}, {"c", 3, 4}, {"island", 50, 50}},
      {{"a", "b", std::nullopt}, {"b", "c", std::nullopt}});
  ASSERT_TRUE(graph.ok()) << graph.status();
  const DistanceOracle oracle(&*graph);
  EXPECT_DOUBLE_EQ(oracle.Distance("a", "c"), 7);
  EXPECT_DOUBLE_EQ(oracle.AsFunction()("c", "a"), 7);
  EXPECT_THAT(oracle.Route("a", "c"), ElementsAre("b", "c"));
  EXPECT_DOUBLE_EQ(oracle.Distance("a", "island"), 0);
  EXPECT_DOUBLE_EQ(oracle.Distance("a", "nowhere"), 0);
  EXPECT_TRUE(oracle.Route("nowhere", "a").empty());
}

}  // namespace
}  // namespace losae::search
