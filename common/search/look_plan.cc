#include "common/search/look_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace losae::search {

absl::Status LookGeometry::Validate() const {
  if (aim_heights_m.empty() || yaw_offsets.empty())
    return absl::InvalidArgumentError("scan_aim_heights_m and scan_yaw_offsets must not be empty");
  for (size_t i = 0; i < aim_heights_m.size(); ++i) {
    if (!std::isfinite(aim_heights_m[i]) || (i > 0 && aim_heights_m[i] < aim_heights_m[i - 1]))
      return absl::InvalidArgumentError("scan_aim_heights_m must be finite and ascending");
  }
  for (double yaw : yaw_offsets) {
    if (!std::isfinite(yaw)) return absl::InvalidArgumentError("scan_yaw_offsets must be finite");
  }
  if (!(parallax_m >= 0 && parallax_m <= 0.7) ||
      !(parallax_height_m > 0 && parallax_height_m <= 1.6)) {
    return absl::InvalidArgumentError(
        "scan_parallax_m must be within 0..0.7 and scan_parallax_height_m within (0, 1.6] (the "
        "arm's reach)");
  }
  if (!(within_m >= 0) || !std::isfinite(within_m))
    return absl::InvalidArgumentError("scan_within_m must be >= 0 (0: look from the waypoint)");
  if (!(side_view_distance_m >= 0) || !std::isfinite(side_view_distance_m))
    return absl::InvalidArgumentError("side_view_distance_m must be >= 0 (0: no side views)");
  if (!std::isfinite(side_view_angle))
    return absl::InvalidArgumentError("side_view_angle must be finite");
  if (!(neighbourhood_m >= 0 && neighbourhood_m <= 5) || !(view_half_angle > 0 && view_half_angle <= 1.2) ||
      !(view_half_angle_vertical > 0 && view_half_angle_vertical <= 1.2))
    return absl::InvalidArgumentError(
        "neighbourhood_m must be within 0..5, view_half_angle and view_half_angle_vertical within "
        "(0, 1.2] radians");
  if (!(look_around_shelf_m >= 0 && look_around_shelf_m <= 3))
    return absl::InvalidArgumentError("look_around_shelf_m must be within 0 and 3 (0: none)");
  if (look_around_headings < 1 || look_around_headings > 36)
    return absl::InvalidArgumentError("look_around_headings must be within 1..36");
  if (look_around_raised_headings < 1 || look_around_raised_headings > 36)
    return absl::InvalidArgumentError("look_around_raised_headings must be within 1..36");
  if (!(above_m >= 0 && above_m <= 2))
    return absl::InvalidArgumentError("above_m must be within 0 and 2 (0: no view above)");
  if (!(look_around_distance_m > 0 && look_around_distance_m <= 10) ||
      !(look_around_near_m >= 0 && look_around_near_m <= look_around_distance_m)) {
    return absl::InvalidArgumentError(
        "look_around_distance_m must be within (0, 10] and look_around_near_m within 0 and it");
  }
  if (!(put_by_far_m == 0 ||
        (put_by_near_m >= 0 && put_by_far_m >= put_by_near_m && put_by_far_m <= 5)) ||
      !(object_size_m > 0 && object_size_m <= 5) || !(hand_height_m > 0 && hand_height_m <= 3)) {
    return absl::InvalidArgumentError(
        "put_by_near_m must be within 0 and put_by_far_m (at most 5; 0: no hidden share), "
        "object_size_m within (0, 5] and hand_height_m within (0, 3]");
  }
  return absl::OkStatus();
}

namespace {

// Whether the segment from `a` to `b` passes through the axis-aligned box [lo, hi] (slabs).
bool SegmentHitsBox(const geometry::Vec3& a, const geometry::Vec3& b, const geometry::Vec3& lo,
                    const geometry::Vec3& hi) {
  const double from[3] = {a.x, a.y, a.z};
  const double step[3] = {b.x - a.x, b.y - a.y, b.z - a.z};
  const double low[3] = {lo.x, lo.y, lo.z};
  const double high[3] = {hi.x, hi.y, hi.z};
  double enter = 0, leave = 1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(step[i]) < 1e-12) {
      if (from[i] < low[i] || from[i] > high[i]) return false;
      continue;
    }
    double t0 = (low[i] - from[i]) / step[i], t1 = (high[i] - from[i]) / step[i];
    if (t0 > t1) std::swap(t0, t1);
    enter = std::max(enter, t0);
    leave = std::min(leave, t1);
    if (enter > leave) return false;
  }
  return true;
}

// A view's lower and upper edges, as angles down from level, when it is aimed at a point `aim_z`
// high and `out` away from a camera `hand_z` high.
struct ViewEdges {
  double lower;
  double upper;
};

ViewEdges EdgesOf(const LookGeometry& geometry, double hand_z, double aim_z, double out) {
  const double pitch = std::atan2(hand_z - aim_z, out);
  return {pitch + geometry.view_half_angle_vertical, pitch - geometry.view_half_angle_vertical};
}

}  // namespace

double HiddenShare(const LookGeometry& geometry, const geometry::Vec3& standing,
                   const geometry::Vec3& object, const std::vector<geometry::Vec3>& occluders) {
  if (!(geometry.put_by_far_m > 0)) return 0;
  const double size = geometry.object_size_m, half = size / 2, margin = size / 4;
  std::vector<geometry::Vec3> hands = {{standing.x, standing.y, geometry.hand_height_m}};
  const double dx = object.x - standing.x, dy = object.y - standing.y;
  const double reach = std::hypot(dx, dy);
  if (geometry.parallax_m > 0 && reach > 1e-9) {
    const double nx = -dy / reach, ny = dx / reach;
    for (double side : {geometry.parallax_m, -geometry.parallax_m})
      hands.push_back({standing.x + side * nx, standing.y + side * ny, geometry.parallax_height_m});
  }
  std::vector<double> heights = {object.z};
  if (object.z > 0) heights.push_back(0);
  constexpr int kAngles = 24, kRings = 3;
  int places = 0, hidden = 0;
  for (double height : heights) {
    for (int ring = 0; ring < kRings; ++ring) {
      const double r = geometry.put_by_near_m +
                       (geometry.put_by_far_m - geometry.put_by_near_m) * ring / (kRings - 1);
      for (int k = 0; k < kAngles; ++k) {
        const double a = 2 * M_PI * k / kAngles;
        const geometry::Vec3 thing = {object.x + r * std::cos(a), object.y + r * std::sin(a),
                                      height + half};
        // Nothing lies inside another thing.
        bool inside = false;
        for (const geometry::Vec3& o : occluders) {
          inside |= std::abs(thing.x - o.x) < size && std::abs(thing.y - o.y) < size &&
                    height < o.z + size && height + size > o.z;
        }
        if (inside) continue;
        ++places;
        bool seen = false;
        for (const geometry::Vec3& hand : hands) {
          bool blocked = false;
          for (const geometry::Vec3& o : occluders) {
            blocked |= SegmentHitsBox(hand, thing, {o.x - half - margin, o.y - half - margin, o.z - margin},
                                      {o.x + half + margin, o.y + half + margin, o.z + size + margin});
          }
          seen |= !blocked;
        }
        hidden += !seen;
      }
    }
  }
  return places > 0 ? static_cast<double>(hidden) / places : 0;
}

std::map<std::string, std::vector<StopObject>> StopObjects(
    const LookGeometry& geometry, const std::map<std::string, geometry::Vec3>& waypoints,
    const std::vector<PlacedCandidate>& objects) {
  std::map<std::string, std::vector<const PlacedCandidate*>> at;
  for (const PlacedCandidate& o : objects) at[o.waypoint_id].push_back(&o);
  std::map<std::string, std::vector<StopObject>> stops;
  for (const auto& [waypoint, here] : at) {
    auto standing = waypoints.find(waypoint);
    if (standing == waypoints.end()) continue;
    std::vector<geometry::Vec3> occluders;
    for (const PlacedCandidate* o : here) occluders.push_back(o->position);
    std::vector<StopObject>& out = stops[waypoint];
    for (const PlacedCandidate* o : here) {
      out.push_back({o->label, o->probability,
                     HiddenShare(geometry, standing->second, o->position, occluders)});
    }
  }
  return stops;
}

std::vector<Look> PlanLooks(const LookGeometry& geometry, const geometry::Vec3& object,
                            const std::optional<geometry::Vec3>& standing) {
  std::vector<geometry::Vec3> aims;
  if (object.z <= geometry.aim_heights_m.back()) {
    for (double z : geometry.aim_heights_m) aims.push_back({object.x, object.y, z});
  } else {
    // What is left by a higher object (on a shelf, a hook) lies on it or dropped below it: the
    // views aimed at it from a metre or more hold little of the ground under it (a farm's saddle
    // lay on the ground under its bridle 1.5 m up, fertilizer by a pot on a 1.2 m shelf, both
    // below every view of the object), so the ground is looked at too, then the object itself.
    aims = {{object.x, object.y, geometry.aim_heights_m.front()}, object};
  }
  std::vector<Look> looks;
  for (const geometry::Vec3& aim : aims) {
    for (double offset : geometry.yaw_offsets) looks.push_back({aim, offset, 0, std::nullopt});
  }
  if (standing.has_value() && geometry.above_m > 0) {
    const double out = std::hypot(object.x - standing->x, object.y - standing->y);
    const double hand = geometry.hand_height_m;
    // The highest the aims' views hold at the object's distance.
    double top = -1e9;
    for (const geometry::Vec3& aim : aims)
      top = std::max(top, hand - out * std::tan(EdgesOf(geometry, hand, aim.z, out).upper));
    const double above = object.z + geometry.above_m;
    if (top < above) looks.push_back({{object.x, object.y, above}, 0, 0, std::nullopt});
  }
  if (geometry.parallax_m > 0) {
    geometry::Vec3 level = aims.front();
    for (const geometry::Vec3& aim : aims) {
      if (std::abs(aim.z - object.z) < std::abs(level.z - object.z)) level = aim;
    }
    for (double side : {geometry.parallax_m, -geometry.parallax_m})
      looks.push_back({level, 0, side, geometry.parallax_height_m});
  }
  return looks;
}

std::vector<Look> RingLooks(const geometry::Vec3& standing, int views, double distance_m,
                            double height_m, double first_heading) {
  std::vector<Look> looks;
  const double step = 2 * M_PI / views;
  for (int i = 0; i < views; ++i) {
    const double heading = first_heading + i * step;
    looks.push_back({{standing.x + distance_m * std::cos(heading),
                      standing.y + distance_m * std::sin(heading), height_m},
                     0,
                     0,
                     std::nullopt});
  }
  return looks;
}

std::vector<Look> PlanLookAround(const LookGeometry& geometry, const geometry::Vec3& standing) {
  std::vector<Look> looks;
  const auto ring = [&](int views, double distance, double height) {
    const std::vector<Look> more = RingLooks(standing, views, distance, height);
    looks.insert(looks.end(), more.begin(), more.end());
  };
  const double ground = geometry.aim_heights_m.front();
  if (geometry.look_around_near_m > 0)
    ring(geometry.look_around_headings, geometry.look_around_near_m, ground);
  for (double height : geometry.aim_heights_m) {
    ring(height == ground ? geometry.look_around_headings : geometry.look_around_raised_headings,
         geometry.look_around_distance_m, height);
  }
  if (geometry.look_around_shelf_m > 0)
    ring(geometry.look_around_raised_headings, geometry.look_around_distance_m,
         geometry.look_around_shelf_m);
  return looks;
}

std::vector<Look> PlanNeighbourhoodLooks(const LookGeometry& geometry,
                                         const geometry::Vec3& standing,
                                         const std::vector<geometry::Vec3>& objects) {
  if (!(geometry.neighbourhood_m > 0) || !(geometry.look_around_near_m > 0) || objects.empty())
    return {};
  // The ground under the robot's own body holds nothing a view from the hand could show.
  constexpr double kNearestGroundM = 0.5;
  constexpr int kHeadings = 360;
  const double step = 2 * M_PI / kHeadings;
  const auto heading_index = [&](double angle) {
    const int i = static_cast<int>(std::lround(angle / step)) % kHeadings;
    return i < 0 ? i + kHeadings : i;
  };
  const int half_width = static_cast<int>(geometry.view_half_angle / step);
  // Per heading, the ground the objects' views hold (from, to; metres from `standing`) and the
  // ground the neighbourhoods reach along it.
  constexpr double kFar = 1e9;
  std::vector<double> held_from(kHeadings, kFar), held_to(kHeadings, 0.0);
  std::vector<double> reached_from(kHeadings, kFar), reached_to(kHeadings, 0.0);
  for (const geometry::Vec3& object : objects) {
    for (const Look& look : PlanLooks(geometry, object)) {
      if (look.sideways_m != 0) continue;  // the parallax views look past the object, not round it
      const double hand = look.hand_height_m.value_or(geometry.hand_height_m);
      const double out = std::hypot(look.aim.x - standing.x, look.aim.y - standing.y);
      const ViewEdges edges = EdgesOf(geometry, hand, look.aim.z, out);
      // The ground between where the lower and upper edges meet it.
      const double from = edges.lower >= M_PI / 2 ? 0.0 : hand / std::tan(edges.lower);
      const double to = edges.upper <= 0 ? kFar : hand / std::tan(edges.upper);
      const int centre =
          heading_index(std::atan2(look.aim.y - standing.y, look.aim.x - standing.x) + look.yaw_offset);
      for (int i = centre - half_width; i <= centre + half_width; ++i) {
        const int h = (i % kHeadings + kHeadings) % kHeadings;
        held_from[h] = std::min(held_from[h], from);
        held_to[h] = std::max(held_to[h], to);
      }
    }
    const double dx = object.x - standing.x, dy = object.y - standing.y;
    for (int i = 0; i < kHeadings; ++i) {
      // Where the ground along heading i (from kNearestGroundM out) is within the neighbourhood.
      const double ux = std::cos(i * step), uy = std::sin(i * step);
      const double along = dx * ux + dy * uy, across = std::abs(dx * uy - dy * ux);
      if (across > geometry.neighbourhood_m) continue;
      const double chord = std::sqrt(geometry.neighbourhood_m * geometry.neighbourhood_m - across * across);
      if (along + chord < kNearestGroundM) continue;
      reached_from[i] = std::min(reached_from[i], std::max(kNearestGroundM, along - chord));
      reached_to[i] = std::max(reached_to[i], along + chord);
    }
  }
  // Each run of left-out headings gets the fewest views that hold it, spread evenly along it
  // (a few degrees left at a run's ends are within a view's margin).
  constexpr int kSlack = 3;
  const auto left_out = [&](int i) {
    const int h = i % kHeadings;
    return reached_from[h] < kFar && (reached_from[h] < held_from[h] || reached_to[h] > held_to[h]);
  };
  int start = 0;  // a heading not left out, so that no run is split
  while (start < kHeadings && left_out(start)) ++start;
  std::vector<Look> looks;
  for (int i = start; i < start + kHeadings;) {
    if (!left_out(i)) {
      ++i;
      continue;
    }
    int end = i;
    while (end + 1 < start + kHeadings && left_out(end + 1)) ++end;
    const int length = end - i + 1;
    const int views = std::max(1, (length - kSlack + 2 * half_width) / (2 * half_width + 1));
    for (int k = 0; k < views; ++k) {
      const double heading = (i + length * (k + 0.5) / views - 0.5) * step;
      looks.push_back({{standing.x + geometry.look_around_near_m * std::cos(heading),
                        standing.y + geometry.look_around_near_m * std::sin(heading),
                        geometry.aim_heights_m.front()},
                       0,
                       0,
                       std::nullopt});
    }
    i = end + 1;
  }
  return looks;
}

int LooksPerObject(const LookGeometry& geometry) {
  return static_cast<int>(geometry.aim_heights_m.size() * geometry.yaw_offsets.size()) +
         (geometry.parallax_m > 0 ? 2 : 0);
}

bool WalkNearFirst(const LookGeometry& geometry, const geometry::Vec3& object,
                   const geometry::Vec3& standing) {
  return geometry.within_m > 0 &&
         std::hypot(object.x - standing.x, object.y - standing.y) > geometry.within_m;
}

std::vector<geometry::Vec3> SideViewpoints(const LookGeometry& geometry,
                                           const geometry::Vec3& object,
                                           const geometry::Vec3& from) {
  if (!(geometry.side_view_distance_m > 0)) return {};
  const double away = std::atan2(from.y - object.y, from.x - object.x);
  std::vector<geometry::Vec3> viewpoints;
  for (double side : {geometry.side_view_angle, -geometry.side_view_angle}) {
    const double a = away + side;
    viewpoints.push_back({object.x + geometry.side_view_distance_m * std::cos(a),
                          object.y + geometry.side_view_distance_m * std::sin(a), 0});
  }
  return viewpoints;
}

std::vector<size_t> FacingOrder(const std::vector<geometry::Vec3>& objects,
                                const geometry::Vec3& standing, double yaw) {
  std::vector<double> bearing;
  for (const geometry::Vec3& o : objects)
    bearing.push_back(std::atan2(o.y - standing.y, o.x - standing.x));
  const auto turn = [](double from, double to) {
    return std::abs(std::remainder(to - from, 2 * M_PI));
  };
  std::vector<size_t> order(objects.size());
  std::iota(order.begin(), order.end(), 0);
  if (objects.size() <= kFacingOrderExactUpTo) {
    std::vector<size_t> best = order;
    double least = std::numeric_limits<double>::infinity();
    do {
      double total = 0, facing = yaw;
      for (size_t i : order) {
        total += turn(facing, bearing[i]);
        facing = bearing[i];
      }
      if (total < least - 1e-12) {
        least = total;
        best = order;
      }
    } while (std::next_permutation(order.begin(), order.end()));
    return best;
  }
  std::vector<size_t> greedy;
  std::vector<bool> taken(objects.size(), false);
  double facing = yaw;
  for (size_t k = 0; k < objects.size(); ++k) {
    size_t next = 0;
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < objects.size(); ++i) {
      if (!taken[i] && turn(facing, bearing[i]) < nearest) {
        nearest = turn(facing, bearing[i]);
        next = i;
      }
    }
    taken[next] = true;
    greedy.push_back(next);
    facing = bearing[next];
  }
  return greedy;
}

double ScanSeconds(const TimeModel& time, int objects) {
  return time.scan_seconds_per_stop + time.scan_seconds_per_object * objects;
}

int LookAroundViews(const LookGeometry& geometry) {
  return static_cast<int>(PlanLookAround(geometry, {0, 0, 0}).size());
}

double LookAroundObjectLooks(const LookGeometry& geometry) {
  return static_cast<double>(LookAroundViews(geometry)) / std::max(1, LooksPerObject(geometry));
}

double LookAroundSeconds(const TimeModel& time, const LookGeometry& geometry) {
  return time.scan_seconds_per_stop + time.scan_seconds_per_object * LookAroundObjectLooks(geometry);
}

double SideViewWalkM(const LookGeometry& geometry) {
  return geometry.side_view_distance_m * (1 + 2 * std::sin(geometry.side_view_angle));
}

double SideViewSeconds(const TimeModel& time, const LookGeometry& geometry, int objects) {
  return objects * (SideViewWalkM(geometry) / time.walk_speed_mps + 2 * time.scan_seconds_per_object);
}

}  // namespace losae::search
