// The looks of a stop's scan, planned from the search's look geometry: which views the arm camera
// takes of each remembered object, where the robot stands for the side views, and what the scan
// costs under the time model (the price the planner, the side-view rule and the ETA use). The
// orchestrator executes the plan with the robot; nothing here moves anything. Pure.
#ifndef LOSAE_COMMON_SEARCH_LOOK_PLAN_H_
#define LOSAE_COMMON_SEARCH_LOOK_PLAN_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "common/geometry/se3.h"
#include "common/search/time_left.h"

namespace losae::search {

// How a stop is looked at (the orchestrator's scan; PlanLooks turns it into views).
struct LookGeometry {
  // Extra camera yaws around each remembered object at a stop.
  std::vector<double> yaw_offsets = {0.0, -0.4, 0.4};
  // The heights things are put at (the ground, a table), ascending: a remembered object no higher
  // than the last is looked at at each (measured in the simulator: a bucket on the ground by a tub
  // on a stand, and bags on a table by a crate on the ground, fell outside a view aimed at the
  // remembered object).
  std::vector<double> aim_heights_m = {0.2, 0.9};
  // Besides those looks, two with the hand moved this far to either side of the line of sight,
  // at parallax_height_m, aimed at the object's own height: a thing right behind an object of its
  // height shows from beside it (measured in the simulator on two development farms: apples
  // 0.3-0.35 m behind a basket on a table, unseen from the waypoint, read at 0.96 and 0.91 from
  // 0.5 m to one side with the hand 1.2 m high; from 0.3 m, or 0.4 m, one of them was not). Lower
  // than the scan's 1.5 m, the hand stays within reach of Spot's arm (0.98 m) that far to the
  // side. 0: none.
  double parallax_m = 0.5;
  double parallax_height_m = 1.2;
  // The paper's scan: the robot walks to within this distance (body centre to object) of each
  // remembered object farther than that before looking at it from above. 0, the default: every
  // object is looked at from the waypoint. Off by measurement (sim, 0.8 against 0): on a
  // development farm it raised first-pass detection from 0.86 to 1.00; on four farms generated
  // afterwards (seed 90523, 64 episodes) it caught no further target and its walks cut SPL by
  // 0.02-0.06 on each.
  double within_m = 0;
  // When the target is not in sight from the waypoint: views from either side of the remembered
  // object, this far from it and this far round (radians) from the waypoint's line of sight.
  // 0: no side views.
  double side_view_distance_m = 0.9;
  double side_view_angle = 1.1;
  // A waypoint is looked around when nothing remembered there explains the target's absence
  // (something may have been moved to it): this many views at even headings at each of the aim
  // heights, aimed this far from the robot. Six views of the hand camera's 60° cover the circle;
  // aimed 2 m out, one ring at the ground and one at a table's height hold both what lies on the
  // ground and what stands on a table 1-4 m away (measured in the simulator on an unseen farm: a
  // drill bit on a table 2.3 m away was not in the ground ring's view).
  int look_around_headings = 6;
  // The rings aimed above the ground (a table's height, the shelf ring) take this many: the hand
  // stands ahead of the body, and a box on a shelf or a table by the waypoint can be 0.4-0.55 m
  // from the camera, 35-45° wide, whole in a 60° view only near its middle (measured in the
  // simulator with the exploration's rings from a still body, one box at 24 bearings by each of
  // 360 waypoints, 0-1.5 m up and 0.6-0.9 m out: these rings at six views missed 14, every one
  // 0.8 m up or more; at eight, 4).
  int look_around_raised_headings = 8;
  double look_around_distance_m = 2.0;
  // And a ring aimed at this height as far out, a little above the hand: the others' views reach
  // from the ground up to about a metre and a half 2 m out but stop below a shelf or a hook at
  // the robot's side (measured in the simulator: the exploration missed five of the 190 objects
  // of eight generate_farms --clutter wide farms, every one 1.2-1.5 m up within 0.85 m of its
  // waypoint). Aimed at 1.7 m, a box on a 1.5 m shelf 0.6 m off is in the view. 0: none.
  double look_around_shelf_m = 1.7;
  // And a ring at the ground this near: from the hand's 1.5 m the 2 m rings' views start about
  // 1 m out (measured in the simulator: a drill bit 0.74 m from a waypoint, beside a drill carried
  // there, was under every view); aimed 1 m out, the view holds the ground from 0.4 m to 2.8 m.
  // 0: none.
  double look_around_near_m = 1.0;
  // What is put down by a remembered object may lie this far from it (a worker's reach from where
  // they stood at it). Around an object closer to the robot than that and a little more, the
  // views aimed at the object leave out much of that ground: it reaches round the robot's sides
  // (measured in the simulator on an unseen farm: gloves on the ground 0.7 m from the waypoint,
  // 1.1 m from the shears it lay by, 60° off every view of the shears; seen only on a second
  // visit, after 230 m; and a funnel on the ground 0.63 m from the waypoint, 1.1 m from a fuel can
  // 1.8 m off on the same heading, under the bottom of every view of the can: 1,209 s instead of
  // 374 s). 0: no such views.
  double neighbourhood_m = 1.2;
  // The half width of the ground a view holds in the looks' reckoning: the hand camera's 30°, less
  // a margin for a thing at the edge of the frame, which is not read whole.
  double view_half_angle = 0.45;
  // And its half height (the camera's 23.5°, 480 rows at fy 552, less the same margin): a view
  // aimed at an object a metre or two off holds the ground from some way out only, not the ground
  // at the robot's feet along the same heading.
  double view_half_angle_vertical = 0.34;
  // What the waypoint's looks cannot see, in the side-view rule's reckoning (HiddenShare): a thing
  // left by a remembered object lies on a ring this near and this far from it, at its height or
  // on the ground; remembered objects are boxes of object_size_m (the simulator's; a detector's
  // boxes would say) and the scan's hand is hand_height_m up (RobotSession::scan_hand_in_body).
  // put_by_far_m 0: no such reckoning (a stop misses at the detector's rate alone).
  double put_by_near_m = 0.3;
  double put_by_far_m = 0.6;
  double object_size_m = 0.3;
  double hand_height_m = 1.5;
  // What is put on a shelf above a remembered object stands up to this much higher. Aimed at the
  // object (or below it) from near, the views stop under that (measured in the simulator on an
  // unseen farm: twine on a shelf 0.58 m above a hay bale 0.8 m up, 0.77 m from the waypoint,
  // above every view of the bale, missed at the first visit in 2 of 2 trials); when the highest
  // of them holds less than this above the object at its distance from where the robot stands,
  // one more view is aimed this high above it. 0: none.
  double above_m = 0.6;
  // Before an object's views the body turns in place to face it (FacingOrder: the stop's objects
  // in the order that turns it least). The hand stands 0.2 m ahead of the body: with the body
  // turned across the line of sight every view of the object is shifted up to 0.2 m to one side
  // and one of the parallax views is beside or behind the body, so what shows past an object
  // depends on the way the robot came. Off by measurement (simulator, a turn priced at 1 rad/s):
  // on two unseen farms it found at the first visit a pencil 0.4 m behind a clipboard 2 m off and
  // a sponge 0.37 m behind a bucket 2.8 m off, each missed there on one arrival (245 m and 177 m
  // walked before the find; those farms are development now); on the eight farms of a seed
  // generated afterwards (58417, varied and wide clutter, 124 episodes) it found nothing the
  // arrival had hidden, lost a funnel the arrival had shown (first-pass 1.00 → 0.99, worst ratio
  // 1.68 → 6.00 on that farm), SPL 0.701 → 0.696, and the turns took the mean time from 260 s to
  // 289 s (285 s in FacingOrder's order). On a robot whose arm cannot reach beside or behind its
  // body, turn it on.
  bool face_objects = false;

  absl::Status Validate() const;
};

// One view of the hand camera: aimed at `aim`, turned by `yaw_offset` about it, with the hand
// `sideways_m` to the side of the line of sight and, when set, at `hand_height_m`.
struct Look {
  geometry::Vec3 aim;
  double yaw_offset = 0;
  double sideways_m = 0;
  std::optional<double> hand_height_m;
};

// The views of one remembered object from where the robot stands. What is left by an object may
// lie on the ground beside it or on the table above it, and one view of the hand camera (±23°
// vertically) does not hold both from a metre away: an object low enough is looked at at each of
// the heights things are put at, a higher one (on a shelf) at the ground under it and at itself;
// each aim at every yaw offset; then the two parallax views at the aim nearest the object's own
// height (what it hides sits beside it).
// With `standing` (where the robot looks from), and an object near enough that its views stop
// below what a shelf above it holds (LookGeometry::above_m), one view more aimed above it.
std::vector<Look> PlanLooks(const LookGeometry& geometry, const geometry::Vec3& object,
                            const std::optional<geometry::Vec3>& standing = std::nullopt);

// `views` views at even headings from `first_heading` (radians from +x), each aimed `distance_m`
// from `standing` at `height_m`: a ring of a look around (and of an exploration's raised views).
std::vector<Look> RingLooks(const geometry::Vec3& standing, int views, double distance_m,
                            double height_m, double first_heading = 0);

// The views of a look around from `standing`: rings (starting along +x) at the ground near the
// robot, then one at each aim height farther out, then the shelf ring; look_around_headings views
// each at the ground, look_around_raised_headings above it.
std::vector<Look> PlanLookAround(const LookGeometry& geometry, const geometry::Vec3& standing);

// The views of the near ground (as the look round's near ring, PlanLookAround) at the headings
// from `standing` along which some object's neighbourhood (LookGeometry::neighbourhood_m) reaches
// ground that none of the objects' own views (PlanLooks, from a hand hand_height_m above
// `standing`) holds: at a heading no view points along, or nearer the robot or farther than
// the views along it reach down or out (each view's ground from its pitch and
// view_half_angle_vertical). None when every such piece of ground is held. Each spans twice the
// view half angle; together they hold every heading left out.
std::vector<Look> PlanNeighbourhoodLooks(const LookGeometry& geometry,
                                         const geometry::Vec3& standing,
                                         const std::vector<geometry::Vec3>& objects);

// The views PlanLooks takes of an object no higher than the scan's top aim height (the usual
// case; what ScanSeconds' seconds per object buy).
int LooksPerObject(const LookGeometry& geometry);

// Whether the robot first walks nearer to `object` (LookGeometry::within_m) than `standing`.
bool WalkNearFirst(const LookGeometry& geometry, const geometry::Vec3& object,
                   const geometry::Vec3& standing);

// Where the robot stands for the side views of `object`, first looked at from `from`: a step off
// that line of sight to either side (none without a side-view distance).
std::vector<geometry::Vec3> SideViewpoints(const LookGeometry& geometry,
                                           const geometry::Vec3& object,
                                           const geometry::Vec3& from);

// The share of where a thing left by `object` may lie (LookGeometry::put_by_*) that no view of
// `object` from `standing` shows past the boxes of `occluders` (the stop's remembered objects,
// `object` among them): the scan's hand and the two parallax views (PlanLooks) each look along a
// straight line, and a thing counts as seen from one when that line passes no box closer than a
// quarter of a box (a marker cut by an edge is not read). Things right behind an object of their
// height, or under a low one, are what it counts; what only a side view shows.
double HiddenShare(const LookGeometry& geometry, const geometry::Vec3& standing,
                   const geometry::Vec3& object, const std::vector<geometry::Vec3>& occluders);

// A remembered object where it stands and p(target | it).
struct PlacedCandidate {
  std::string label;
  std::string waypoint_id;
  geometry::Vec3 position;
  double probability = 0;
};
// A stop's remembered object as the side-view rule weighs it: p(target | it) and the share of
// where a thing left by it may lie that the waypoint's looks cannot see (HiddenShare).
struct StopObject {
  std::string label;
  double probability = 0;
  double hidden = 0;
};
// Per waypoint with a known position, its objects (in order) with the HiddenShare of each from
// the waypoint, the stop's other objects in the way.
std::map<std::string, std::vector<StopObject>> StopObjects(
    const LookGeometry& geometry, const std::map<std::string, geometry::Vec3>& waypoints,
    const std::vector<PlacedCandidate>& objects);

// The order in which to look at `objects` from `standing`, the body facing `yaw` (radians from
// +x), that turns it least when it faces each in turn (the scan does, before an object's views):
// the least total turn over every order for up to kFacingOrderExactUpTo objects, each next the
// nearest by bearing beyond that.
inline constexpr size_t kFacingOrderExactUpTo = 7;
std::vector<size_t> FacingOrder(const std::vector<geometry::Vec3>& objects,
                                const geometry::Vec3& standing, double yaw);

// The scan of a stop with `objects` remembered objects, under the time model: the price the
// planner's expected_time, the side-view rule and the ETA all use.
double ScanSeconds(const TimeModel& time, int objects);

// A look around's views (PlanLookAround), and what they are worth in objects' looks.
int LookAroundViews(const LookGeometry& geometry);
double LookAroundObjectLooks(const LookGeometry& geometry);

// A look around (PlanLookAround), priced per view as an object's looks are.
double LookAroundSeconds(const TimeModel& time, const LookGeometry& geometry);

// The side views of a stop with `objects` remembered objects: out to the first viewpoint (about
// the side-view distance), across to the second (the chord), a look from each.
double SideViewSeconds(const TimeModel& time, const LookGeometry& geometry, int objects);
// The walk of one object's side views.
double SideViewWalkM(const LookGeometry& geometry);

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_LOOK_PLAN_H_
