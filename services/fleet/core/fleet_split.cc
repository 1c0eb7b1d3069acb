#include "services/fleet/core/fleet_split.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "absl/strings/str_cat.h"
#include "common/search/look_plan.h"

namespace losae::fleet {
namespace {

// A place with no probability still has to be searched (the coverage): it competes with this
// much, so that among such places the one done soonest goes first.
constexpr double kCoverageWeight = 1e-9;

class Distances {
 public:
  explicit Distances(const world::WaypointGraph& graph) : graph_(graph) {}
  double Between(int from, int to) {
    auto it = from_.find(from);
    if (it == from_.end()) it = from_.emplace(from, graph_.From(from)).first;
    return it->second.distance[static_cast<size_t>(to)];
  }

 private:
  const world::WaypointGraph& graph_;
  std::map<int, world::ShortestPaths> from_;
};

double ValueAt(const std::map<std::string, double>& values, const std::string& key) {
  auto it = values.find(key);
  return it == values.end() ? 0.0 : it->second;
}

const RobotPace& PaceOf(const SplitInput& input, size_t robot) {
  const std::optional<RobotPace>& own = input.robots[robot].pace;
  return own.has_value() ? *own : input.pace;
}

// Walking from `from` to `to` and searching `to`, for `robot`.
double LegSeconds(const SplitInput& input, Distances& distances, size_t robot, int from,
                  const std::string& to) {
  const RobotPace& pace = PaceOf(input, robot);
  auto it = input.objects.find(to);
  const int objects = it == input.objects.end() ? 0 : it->second;
  const double stop = objects > 0 ? search::ScanSeconds(pace.time, objects) : pace.look_around_seconds;
  return distances.Between(from, *input.graph->IndexOf(to)) / pace.time.walk_speed_mps + stop;
}

bool Remembered(const SplitInput& input, const std::string& waypoint) {
  auto it = input.objects.find(waypoint);
  return it != input.objects.end() && it->second > 0;
}

absl::Status Validate(const SplitInput& input) {
  if (input.graph == nullptr) return absl::InvalidArgumentError("the split has no map");
  if (input.robots.empty()) return absl::InvalidArgumentError("the split has no robot");
  if (absl::Status s = input.pace.Validate(); !s.ok()) return s;
  std::set<std::string> seen;
  for (const SplitRobot& r : input.robots) {
    if (r.pace.has_value()) {
      if (absl::Status s = r.pace->Validate(); !s.ok())
        return absl::InvalidArgumentError(absl::StrCat("robot ", r.name, ": ", s.message()));
    }
    if (!input.graph->IndexOf(r.waypoint_id).has_value()) {
      return absl::InvalidArgumentError(absl::StrCat("robot ", r.name, " stands at \"",
                                                     r.waypoint_id, "\", which the map lacks"));
    }
  }
  for (const std::string& w : input.waypoints) {
    if (!input.graph->IndexOf(w).has_value())
      return absl::InvalidArgumentError(absl::StrCat("waypoint \"", w, "\" is not on the map"));
    if (!seen.insert(w).second)
      return absl::InvalidArgumentError(absl::StrCat("waypoint \"", w, "\" is given twice"));
  }
  return absl::OkStatus();
}

// Each robot without a remembered place takes, from a robot with two or more, the one nearest
// to it.
void GiveEveryShareARememberedPlace(const SplitInput& input, Distances& distances,
                                    std::vector<Share>* shares) {
  int remembered = 0;
  for (const std::string& w : input.waypoints) remembered += Remembered(input, w) ? 1 : 0;
  if (remembered < static_cast<int>(shares->size())) return;
  const auto count = [&](const Share& share) {
    return std::count_if(share.waypoints.begin(), share.waypoints.end(),
                         [&](const std::string& w) { return Remembered(input, w); });
  };
  for (size_t r = 0; r < shares->size(); ++r) {
    if (count((*shares)[r]) > 0) continue;
    const int at = *input.graph->IndexOf(input.robots[r].waypoint_id);
    double best = world::kUnreachable;
    size_t donor = 0;
    std::string moved;
    for (size_t d = 0; d < shares->size(); ++d) {
      if (d == r || count((*shares)[d]) < 2) continue;
      for (const std::string& w : (*shares)[d].waypoints) {
        if (!Remembered(input, w)) continue;
        const double away = distances.Between(at, *input.graph->IndexOf(w));
        if (away < best) {
          best = away;
          donor = d;
          moved = w;
        }
      }
    }
    if (moved.empty()) continue;
    std::vector<std::string>& from = (*shares)[donor].waypoints;
    from.erase(std::find(from.begin(), from.end(), moved));
    (*shares)[r].waypoints.insert((*shares)[r].waypoints.begin(), moved);
  }
}

// One robot's share in the order its search would roughly take it (each robot's orchestrator
// plans its share exactly; this is for pricing a split): from where the robot is, next the stop
// with the most probability per second of walking there and scanning it (Smith's rule on the
// walk), the places without probability nearest first.
void OrderShare(const SplitInput& input, Distances& distances, size_t robot,
                std::vector<std::string>* share) {
  std::vector<std::string> left = std::move(*share);
  share->clear();
  int at = *input.graph->IndexOf(input.robots[robot].waypoint_id);
  while (!left.empty()) {
    size_t best = 0;
    double best_score = -1;
    for (size_t i = 0; i < left.size(); ++i) {
      const double seconds = LegSeconds(input, distances, robot, at, left[i]);
      const double score = (std::max(0.0, ValueAt(input.probability, left[i])) + kCoverageWeight) /
                           std::max(seconds, 1e-6);
      if (score > best_score) {
        best_score = score;
        best = i;
      }
    }
    share->push_back(left[best]);
    at = *input.graph->IndexOf(left[best]);
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(best));
  }
}

// Each share's finishing time, walked in its order; Σ p · t and Σ p into the sums.
void Walk(const SplitInput& input, Distances& distances, std::vector<Share>* shares,
          double* weighted, double* mass) {
  for (size_t r = 0; r < shares->size(); ++r) {
    int at = *input.graph->IndexOf(input.robots[r].waypoint_id);
    double t = 0;
    for (const std::string& w : (*shares)[r].waypoints) {
      t += LegSeconds(input, distances, r, at, w);
      at = *input.graph->IndexOf(w);
      const double p = ValueAt(input.probability, w);
      *weighted += p * t;
      *mass += p;
    }
    (*shares)[r].seconds = t;
  }
}

double Objective(const SplitInput& input, Distances& distances, std::vector<Share>* shares) {
  double weighted = 0, mass = 0;
  Walk(input, distances, shares, &weighted, &mass);
  return mass > 0 ? weighted / mass : 0;
}

// Local search on the greedy split: a waypoint moved from one robot's share to another's (each
// share ordered again) whenever that lowers the expected time to find, until no move does or
// the passes run out. Larger maps keep the greedy split (each pass prices every move).
constexpr int kMaxImprovedWaypoints = 200;
constexpr int kMaxImprovementPasses = 20;

void Improve(const SplitInput& input, Distances& distances, std::vector<Share>* shares) {
  if (input.waypoints.size() > static_cast<size_t>(kMaxImprovedWaypoints) || shares->size() < 2)
    return;
  int remembered = 0;
  for (const std::string& w : input.waypoints) remembered += Remembered(input, w) ? 1 : 0;
  const bool keep_remembered =
      input.remembered_in_every_share && remembered >= static_cast<int>(shares->size());
  double best = Objective(input, distances, shares);
  for (int pass = 0; pass < kMaxImprovementPasses; ++pass) {
    bool moved = false;
    for (size_t from = 0; from < shares->size(); ++from) {
      for (size_t i = 0; i < (*shares)[from].waypoints.size(); ++i) {
        const std::string w = (*shares)[from].waypoints[i];
        if (keep_remembered && Remembered(input, w) &&
            std::count_if((*shares)[from].waypoints.begin(), (*shares)[from].waypoints.end(),
                          [&](const std::string& x) { return Remembered(input, x); }) < 2)
          continue;
        for (size_t to = 0; to < shares->size(); ++to) {
          if (to == from) continue;
          std::vector<Share> tried = *shares;
          tried[from].waypoints.erase(tried[from].waypoints.begin() + static_cast<std::ptrdiff_t>(i));
          tried[to].waypoints.push_back(w);
          OrderShare(input, distances, from, &tried[from].waypoints);
          OrderShare(input, distances, to, &tried[to].waypoints);
          const double objective = Objective(input, distances, &tried);
          if (objective < best - 1e-9) {
            best = objective;
            *shares = std::move(tried);
            moved = true;
            break;
          }
        }
        if (moved) break;
      }
      if (moved) break;
    }
    if (!moved) return;
  }
}

}  // namespace

absl::Status RobotPace::Validate() const {
  if (absl::Status s = time.Validate(); !s.ok()) return s;
  if (!(look_around_seconds >= 0) || !std::isfinite(look_around_seconds))
    return absl::InvalidArgumentError("look_around_seconds must be finite and >= 0");
  return absl::OkStatus();
}

RobotPace DefaultPace(const search::TimeModel& time) {
  return {time, search::LookAroundSeconds(time, search::LookGeometry())};
}

absl::StatusOr<Split> SplitSearch(const SplitInput& input) {
  if (absl::Status s = Validate(input); !s.ok()) return s;
  const world::WaypointGraph& graph = *input.graph;
  Distances distances(graph);
  std::vector<int> at;
  std::vector<double> busy_until(input.robots.size(), 0.0);
  Split split;
  for (const SplitRobot& r : input.robots) {
    at.push_back(*graph.IndexOf(r.waypoint_id));
    split.shares.push_back({r.name, {}, 0});
  }
  std::vector<std::string> left = input.waypoints;
  while (!left.empty()) {
    double best_score = -1, best_done = 0;
    size_t best_robot = 0, best_place = 0;
    for (size_t r = 0; r < at.size(); ++r) {
      for (size_t i = 0; i < left.size(); ++i) {
        if (distances.Between(at[r], *graph.IndexOf(left[i])) == world::kUnreachable) continue;
        const double done = busy_until[r] + LegSeconds(input, distances, r, at[r], left[i]);
        const double score =
            (std::max(0.0, ValueAt(input.probability, left[i])) + kCoverageWeight) /
            std::max(done, 1e-6);
        if (score > best_score) {
          best_score = score;
          best_done = done;
          best_robot = r;
          best_place = i;
        }
      }
    }
    if (best_score < 0) break;  // what is left, no robot can reach
    split.shares[best_robot].waypoints.push_back(left[best_place]);
    busy_until[best_robot] = best_done;
    at[best_robot] = *graph.IndexOf(left[best_place]);
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(best_place));
  }
  if (input.remembered_in_every_share) GiveEveryShareARememberedPlace(input, distances, &split.shares);
  for (size_t r = 0; r < split.shares.size(); ++r)
    OrderShare(input, distances, r, &split.shares[r].waypoints);
  Improve(input, distances, &split.shares);
  split.expected_seconds = Objective(input, distances, &split.shares);
  return split;
}

double ExpectedSecondsToFind(const SplitInput& input, const std::vector<Share>& shares) {
  if (!Validate(input).ok() || shares.size() != input.robots.size()) return 0;
  Distances distances(*input.graph);
  std::vector<Share> walked = shares;
  double weighted = 0, mass = 0;
  Walk(input, distances, &walked, &weighted, &mass);
  return mass > 0 ? weighted / mass : 0;
}

}  // namespace losae::fleet
