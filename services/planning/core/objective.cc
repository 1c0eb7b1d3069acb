#include "services/planning/core/objective.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace losae::planning {
namespace {

absl::StatusOr<Ordering> ToOrdering(absl::StatusOr<Solution> solution) {
  if (!solution.ok()) return solution.status();
  return Ordering{std::move(solution->order), solution->optimal, std::move(solution->solver), {}};
}

// losae and expected_distance: the solver finds the order on the instance as it is.
class RouteObjectiveOrdering final : public Objective {
 public:
  explicit RouteObjectiveOrdering(std::unique_ptr<RouteObjective> route)
      : route_(std::move(route)) {}
  absl::string_view name() const override { return route_->name(); }
  absl::StatusOr<Ordering> Order(const OrderContext& context) const override {
    return ToOrdering(context.solver.Solve(context.instance, *route_, context.solver_options));
  }

 private:
  std::unique_ptr<RouteObjective> route_;
};

// The default: expected time until found, solved on the instance in seconds.
class ExpectedTimeOrdering final : public Objective {
 public:
  explicit ExpectedTimeOrdering(const PlanParams& params) : params_(params) {}
  absl::string_view name() const override { return "expected_time"; }
  absl::StatusOr<Ordering> Order(const OrderContext& context) const override {
    const Instance timed =
        TimedInstance(context.instance, context.scan_seconds, params_.walk_speed_mps);
    return ToOrdering(context.solver.Solve(timed, ExpectedTimeObjective(params_.miss_rate),
                                           context.solver_options));
  }

 private:
  PlanParams params_;
};

// The paper's Hottest Object and Hottest Waypoint: go to the one most likely place and search
// around it — the hottest stop first, then every other stop by its distance from there (nearest
// first, ties by waypoint id).
std::vector<int> AroundStop(const OrderContext& context, int hottest) {
  std::vector<int> order(static_cast<size_t>(context.instance.n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (a == hottest || b == hottest) return a == hottest && b != hottest;
    return context.instance.Distance(hottest, a) < context.instance.Distance(hottest, b);
  });
  return order;
}

class HottestObjectOrdering final : public Objective {
 public:
  absl::string_view name() const override { return "hottest_object"; }
  absl::StatusOr<Ordering> Order(const OrderContext& context) const override {
    int hottest = 0;
    double best = -1;
    for (size_t s = 0; s < context.stops.size(); ++s) {
      for (const auto& [probability, label] : context.stops[s].objects) {
        if (probability > best) {  // stops are in id order: ties go to the lower id
          best = probability;
          hottest = static_cast<int>(s);
        }
      }
    }
    return Ordering{AroundStop(context, hottest), false, "rule", {}};
  }
};

class HottestWaypointOrdering final : public Objective {
 public:
  absl::string_view name() const override { return "hottest_waypoint"; }
  absl::StatusOr<Ordering> Order(const OrderContext& context) const override {
    const std::vector<double>& score = context.instance.score;
    const int hottest =
        static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
    return Ordering{AroundStop(context, hottest), false, "rule", {}};
  }
};

// Ablation: objects in descending probability, ignoring distance; a waypoint is visited when its
// first object comes up. Ties by waypoint id, then label.
class ObjectOrderOrdering final : public Objective {
 public:
  absl::string_view name() const override { return "object_order"; }
  absl::StatusOr<Ordering> Order(const OrderContext& context) const override {
    struct Entry {
      double probability;
      int stop;
      const std::string* label;
    };
    std::vector<Entry> entries;
    for (size_t s = 0; s < context.stops.size(); ++s) {
      for (const auto& [probability, label] : context.stops[s].objects) {
        entries.push_back({probability, static_cast<int>(s), &label});
      }
    }
    std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
      if (a.probability != b.probability) return a.probability > b.probability;
      if (a.stop != b.stop) return a.stop < b.stop;  // stops are in waypoint-id order
      return *a.label < *b.label;
    });
    Ordering ordering;
    std::vector<bool> placed(context.stops.size(), false);
    for (const Entry& entry : entries) {
      if (placed[static_cast<size_t>(entry.stop)]) continue;
      placed[static_cast<size_t>(entry.stop)] = true;
      ordering.order.push_back(entry.stop);
    }
    ordering.solver_used = "rule";
    return ordering;
  }
};

// Ablation: waypoints in descending s(w), ignoring distance. Ties by waypoint id.
class WaypointOrderOrdering final : public Objective {
 public:
  absl::string_view name() const override { return "waypoint_order"; }
  absl::StatusOr<Ordering> Order(const OrderContext& context) const override {
    Ordering ordering;
    ordering.order.resize(static_cast<size_t>(context.instance.n));
    std::iota(ordering.order.begin(), ordering.order.end(), 0);
    const std::vector<double>& score = context.instance.score;
    std::stable_sort(ordering.order.begin(), ordering.order.end(), [&](int a, int b) {
      return score[static_cast<size_t>(a)] > score[static_cast<size_t>(b)];
    });
    ordering.solver_used = "rule";
    return ordering;
  }
};

// The paper's Room Search baseline (SEEK-like): rooms ordered by eq. 3 at room level — room score =
// the supplied room probability, distance = geodesic to the room's nearest waypoint from where the
// robot would be (the last stop of the previous room) — and, inside a room, its object waypoints in
// descending supplied similarity. Stops in no room come last, by similarity.
class RoomSearchOrdering final : public Objective {
 public:
  explicit RoomSearchOrdering(double score_weight) : score_weight_(score_weight) {}
  absl::string_view name() const override { return "room_search"; }

  absl::StatusOr<Ordering> Order(const OrderContext& context) const override {
    if (context.query.rooms.empty()) {
      return absl::InvalidArgumentError(
          "objective \"room_search\" needs room probabilities (rooms)");
    }
    std::map<std::string, double> room_probability;
    for (const RoomProbability& room : context.query.rooms) {
      room_probability[room.name] = room.probability;
    }
    // Rooms holding stops, in name order; each room's stops by similarity.
    std::map<std::string, std::vector<int>> members;
    std::vector<int> roomless;
    for (size_t s = 0; s < context.stops.size(); ++s) {
      const std::string& room = context.stops[s].room;
      (room.empty() ? roomless : members[room]).push_back(static_cast<int>(s));
    }
    auto by_similarity = [&](std::vector<int>& stops) {
      std::stable_sort(stops.begin(), stops.end(), [&](int a, int b) {
        return context.stops[static_cast<size_t>(a)].similarity >
               context.stops[static_cast<size_t>(b)].similarity;
      });
    };
    std::vector<std::string> names;
    std::vector<std::vector<int>> inside;
    for (auto& [name, stops] : members) {
      by_similarity(stops);
      names.push_back(name);
      inside.push_back(stops);
    }
    by_similarity(roomless);

    // Room-level instance: asymmetric distances from a room's exit to the next room's nearest
    // waypoint (any waypoint of that room, not only its stops).
    const int m = static_cast<int>(names.size());
    std::vector<std::vector<int>> room_nodes(static_cast<size_t>(m));
    for (int node = 0; node < context.graph.size(); ++node) {
      auto it =
          std::lower_bound(names.begin(), names.end(), context.room_of[static_cast<size_t>(node)]);
      if (it != names.end() && *it == context.room_of[static_cast<size_t>(node)]) {
        room_nodes[static_cast<size_t>(it - names.begin())].push_back(node);
      }
    }
    auto nearest = [&](const world::ShortestPaths& from, int room) {
      double best = world::kUnreachable;
      for (int node : room_nodes[static_cast<size_t>(room)]) {
        best = std::min(best, from.distance[static_cast<size_t>(node)]);
      }
      return best;
    };
    Instance rooms;
    rooms.n = m;
    double total = 0;
    for (const std::string& name : names) {
      auto it = room_probability.find(name);
      rooms.score.push_back(it == room_probability.end() ? 0.0 : it->second);
      total += rooms.score.back();
    }
    for (double& score : rooms.score) score = total > 0 ? score / total : 1.0 / m;
    rooms.dist.assign(static_cast<size_t>(m) * static_cast<size_t>(m), 0.0);
    for (int a = 0; a < m; ++a) {
      rooms.start_distance.push_back(nearest(context.from_start, a));
      const int exit = inside[static_cast<size_t>(a)].back();
      for (int b = 0; b < m; ++b) {
        rooms.dist[static_cast<size_t>(a * m + b)] =
            a == b ? 0.0 : nearest(context.from_stop[static_cast<size_t>(exit)], b);
      }
    }
    LosaeObjective room_cost(score_weight_);
    absl::StatusOr<Solution> room_order =
        context.solver.Solve(rooms, room_cost, context.solver_options);
    if (!room_order.ok()) {
      return absl::Status(
          room_order.status().code(),
          absl::StrCat("room_search over ", m, " rooms: ", room_order.status().message()));
    }
    Ordering ordering;
    ordering.belief.assign(context.stops.size(), 0.0);
    for (int room : room_order->order) {
      const std::vector<int>& stops = inside[static_cast<size_t>(room)];
      ordering.order.insert(ordering.order.end(), stops.begin(), stops.end());
      for (int stop : stops) {
        ordering.belief[static_cast<size_t>(stop)] =
            rooms.score[static_cast<size_t>(room)] / static_cast<double>(stops.size());
      }
    }
    ordering.order.insert(ordering.order.end(), roomless.begin(), roomless.end());
    ordering.solver_used = room_order->solver;
    return ordering;
  }

 private:
  double score_weight_;
};

struct ObjectiveEntry {
  const char* name;
  std::unique_ptr<Objective> (*make)(const PlanParams& params);
};

constexpr ObjectiveEntry kObjectives[] = {
    {"expected_time",
     [](const PlanParams& params) -> std::unique_ptr<Objective> {
       return std::make_unique<ExpectedTimeOrdering>(params);
     }},
    {"losae",
     [](const PlanParams& params) -> std::unique_ptr<Objective> {
       return std::make_unique<RouteObjectiveOrdering>(
           std::make_unique<LosaeObjective>(params.score_weight));
     }},
    {"expected_distance",
     [](const PlanParams&) -> std::unique_ptr<Objective> {
       return std::make_unique<RouteObjectiveOrdering>(
           std::make_unique<ExpectedDistanceObjective>());
     }},
    {"hottest_object",
     [](const PlanParams&) -> std::unique_ptr<Objective> {
       return std::make_unique<HottestObjectOrdering>();
     }},
    {"hottest_waypoint",
     [](const PlanParams&) -> std::unique_ptr<Objective> {
       return std::make_unique<HottestWaypointOrdering>();
     }},
    {"object_order",
     [](const PlanParams&) -> std::unique_ptr<Objective> {
       return std::make_unique<ObjectOrderOrdering>();
     }},
    {"waypoint_order",
     [](const PlanParams&) -> std::unique_ptr<Objective> {
       return std::make_unique<WaypointOrderOrdering>();
     }},
    {"room_search",
     [](const PlanParams& params) -> std::unique_ptr<Objective> {
       return std::make_unique<RoomSearchOrdering>(params.score_weight);
     }},
};

}  // namespace

bool WeighsStopsByProbability(absl::string_view objective) {
  return objective == "expected_time" || objective == "expected_distance";
}

std::vector<std::string> ObjectiveNames() {
  std::vector<std::string> names;
  for (const ObjectiveEntry& entry : kObjectives) names.emplace_back(entry.name);
  return names;
}

absl::StatusOr<std::unique_ptr<Objective>> MakeObjective(absl::string_view name,
                                                         const PlanParams& params) {
  if (name.empty()) name = kDefaultObjective;
  for (const ObjectiveEntry& entry : kObjectives) {
    if (name == entry.name) return entry.make(params);
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown objective \"", name,
                                                 "\" (expected one of ",
                                                 absl::StrJoin(ObjectiveNames(), ", "), ")"));
}

}  // namespace losae::planning
