#include "tools/eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <random>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/hashing/fnv1a.h"
#include "nlohmann/json.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "services/planning/core/planner.h"
#include "services/planning/core/stop_planner.h"

namespace losae::eval {
namespace {

// A seed per (seed, world, trial) that does not depend on the order episodes run in.
uint64_t Mix(uint64_t x) { return hashing::SplitMix64(x); }
uint64_t Hash(const std::string& s) { return hashing::Fnv1a(s); }

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double StdDev(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
// The MAE of one estimate for every value: their median's.
double ConstantMae(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  const double median = v[v.size() / 2];
  double s = 0;
  for (double x : v) s += std::abs(x - median);
  return s / static_cast<double>(v.size());
}

}  // namespace

absl::StatusOr<std::vector<Method>> ParseMethods(const std::string& list) {
  const std::vector<std::string> objectives = planning::ObjectiveNames();
  std::vector<Method> methods;
  for (absl::string_view part : absl::StrSplit(list, ',', absl::SkipWhitespace())) {
    Method m;
    m.label = std::string(part);
    std::string name(part);
    if (absl::EndsWith(name, "+replan")) {
      m.replan = true;
      name.resize(name.size() - std::string("+replan").size());
    }
    m.objective = name;
    if (name == "default" || name == "uniform" || name == "oracle") {
      m.objective = planning::kDefaultObjective;
      m.belief = name == "uniform"  ? Belief::kUniform
                 : name == "oracle" ? Belief::kOracle
                                    : Belief::kReasoning;
    } else if (std::find(objectives.begin(), objectives.end(), name) == objectives.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("unknown method \"", part, "\" (known: default, uniform, oracle, ",
                       absl::StrJoin(objectives, ", "), ", each optionally +replan)"));
    }
    methods.push_back(m);
  }
  if (methods.empty()) return absl::InvalidArgumentError("--methods names no method");
  return methods;
}

std::vector<std::string> TrialStarts(const world::World& world, int trial, int k, uint64_t seed) {
  std::vector<std::string> starts;
  const world::Trial& t = world.trials[static_cast<size_t>(trial)];
  if (!t.random_start() && k > 0) starts.push_back(t.start);
  std::mt19937_64 rng(Mix(seed ^ Mix(Hash(world.name) + static_cast<uint64_t>(trial))));
  std::uniform_int_distribution<size_t> pick(0, world.waypoints.size() - 1);
  while (static_cast<int>(starts.size()) < k) starts.push_back(world.waypoints[pick(rng)].id);
  return starts;
}

std::vector<std::optional<NeighbourMove>> MoveNeighbours(world::World* world, uint64_t seed) {
  std::map<std::string, const world::Waypoint*> waypoints;
  for (const world::Waypoint& w : world->waypoints) waypoints[w.id] = &w;
  std::vector<std::optional<NeighbourMove>> moves;
  for (size_t t = 0; t < world->trials.size(); ++t) {
    world::Trial& trial = world->trials[t];
    const world::Object* neighbour = nullptr;
    double nearest = 0;
    for (const world::Object& o : world->objects) {
      if (o.waypoint != trial.target_waypoint) continue;
      const double d = std::hypot(o.x - trial.target_xyz[0], o.y - trial.target_xyz[1]);
      if (neighbour == nullptr || d < nearest) {
        neighbour = &o;
        nearest = d;
      }
    }
    if (neighbour == nullptr || world->waypoints.size() < 2) {
      moves.emplace_back();
      continue;
    }
    std::mt19937_64 rng(Mix(seed ^ Mix(Hash(world->name) + 7919 * (t + 1))));
    std::uniform_int_distribution<size_t> pick(0, world->waypoints.size() - 1);
    const world::Waypoint* to = nullptr;
    do {
      to = &world->waypoints[pick(rng)];
    } while (to->id == trial.target_waypoint);
    const world::Waypoint& from = *waypoints.at(neighbour->waypoint);
    NeighbourMove move;
    move.label = neighbour->label;
    for (const auto& [id, label] : world::MarkerLabels(*world)) {
      if (label == neighbour->label) move.marker_id = id;
    }
    move.from_waypoint = from.id;
    move.to_waypoint = to->id;
    move.object_xyz = {to->x + neighbour->x - from.x, to->y + neighbour->y - from.y, neighbour->z};
    trial.target_xyz = {move.object_xyz[0] + trial.target_xyz[0] - neighbour->x,
                        move.object_xyz[1] + trial.target_xyz[1] - neighbour->y,
                        trial.target_xyz[2]};
    trial.target_waypoint = to->id;
    moves.push_back(std::move(move));
  }
  return moves;
}

Calibration CalibrationOf(const std::vector<const EpisodeResult*>& episodes, int bins) {
  Calibration c;
  c.bins.resize(static_cast<size_t>(std::max(1, bins)));
  std::vector<double> p_sum(c.bins.size(), 0), hit_sum(c.bins.size(), 0);
  std::vector<double> mass, rank, brier, top_p, top_hit;
  int forecasts = 0;
  for (const EpisodeResult* e : episodes) {
    if (e->belief.empty()) continue;
    std::map<std::string, double> belief = e->belief;
    belief.emplace(e->true_waypoint, 0.0);  // a place the belief left out, at 0
    const double truth = belief.at(e->true_waypoint);
    double score = 0;
    int above = 0;
    for (const auto& [w, p] : belief) {
      const double hit = w == e->true_waypoint ? 1.0 : 0.0;
      score += (p - hit) * (p - hit);
      if (w != e->true_waypoint && p >= truth) ++above;
      const size_t bin = std::min(c.bins.size() - 1,
                                  static_cast<size_t>(std::max(0.0, p) * static_cast<double>(c.bins.size())));
      ++c.bins[bin].count;
      p_sum[bin] += p;
      hit_sum[bin] += hit;
      ++forecasts;
    }
    const auto top = std::max_element(belief.begin(), belief.end(), [](const auto& a, const auto& b) {
      return a.second < b.second;
    });
    top_p.push_back(top->second);
    top_hit.push_back(top->first == e->true_waypoint ? 1.0 : 0.0);
    mass.push_back(truth);
    rank.push_back(1 + above);
    brier.push_back(score);
  }
  c.episodes = static_cast<int>(mass.size());
  if (c.episodes == 0) return c;
  c.true_stop_mass = Mean(mass);
  c.true_stop_rank = Mean(rank);
  c.brier = Mean(brier);
  c.top1_confidence = Mean(top_p);
  c.top1_accuracy = Mean(top_hit);
  for (size_t b = 0; b < c.bins.size(); ++b) {
    CalibrationBin& bin = c.bins[b];
    if (bin.count == 0) continue;
    bin.mean_p = p_sum[b] / bin.count;
    bin.hit_rate = hit_sum[b] / bin.count;
    c.ece += static_cast<double>(bin.count) / forecasts * std::abs(bin.mean_p - bin.hit_rate);
  }
  return c;
}

std::map<std::string, MethodSummary> Summarize(const std::vector<EpisodeResult>& episodes,
                                               const std::vector<Method>& methods) {
  std::map<std::string, MethodSummary> out;
  for (const Method& m : methods) {
    std::vector<double> found, spl, pe, distance, stops, first_pass, agree, seconds;
    std::vector<double> left_error, first_left_error, first_left_actual, first_left_estimate;
    std::vector<double> first_within_p90, first_ratio, first_wall_error, first_wall;
    std::vector<double> first_wall_within_p90, first_wall_ratio, wall_error, wall, wall_within_p90;
    std::vector<double> first_expected_error;
    double worst_ratio = -1;
    int degraded = 0, failed = 0, false_finds = 0, unconfirmed = 0;
    std::vector<const EpisodeResult*> mine;
    for (const EpisodeResult& e : episodes) {
      if (e.method != m.name()) continue;
      mine.push_back(&e);
      if (e.target_stop_searched) first_pass.push_back(e.seen_on_first_visit ? 1 : 0);
      degraded += e.degraded;
      failed += e.failed;
      false_finds += e.false_find;
      unconfirmed += e.unconfirmed_finds;
      if (e.offline_distance_m >= 0) {
        worst_ratio = std::max(worst_ratio, e.distance_m / std::max(1.0, e.offline_distance_m));
        agree.push_back(e.first_plan == e.offline_first_plan ? 1 : 0);
      }
      found.push_back(e.found ? 1 : 0);
      spl.push_back(e.spl);
      pe.push_back(e.pe);
      distance.push_back(e.distance_m);
      seconds.push_back(e.seconds);
      stops.push_back(e.stops_visited);
      for (const TimeLeftSample& sample : e.time_left)
        left_error.push_back(std::abs(sample.estimate_s - sample.actual_s));
      if (!e.time_left.empty()) {
        first_left_error.push_back(std::abs(e.time_left[0].estimate_s - e.time_left[0].actual_s));
        first_left_actual.push_back(e.time_left[0].actual_s);
        first_left_estimate.push_back(e.time_left[0].estimate_s);
        const TimeLeftSample& first = e.time_left[0];
        if (first.p90_s >= 0) first_within_p90.push_back(first.actual_s <= first.p90_s + 1e-9);
        if (first.expected_error_s >= 0) first_expected_error.push_back(first.expected_error_s);
        if (first.actual_s > 0) first_ratio.push_back(first.estimate_s / first.actual_s);
        if (first.wall_s >= 0) {
          first_wall_error.push_back(std::abs(first.estimate_s - first.wall_s));
          first_wall.push_back(first.wall_s);
          if (first.p90_s >= 0) first_wall_within_p90.push_back(first.wall_s <= first.p90_s + 1e-9);
          if (first.wall_s > 0) first_wall_ratio.push_back(first.estimate_s / first.wall_s);
        }
      }
      for (const TimeLeftSample& sample : e.time_left) {
        if (sample.wall_s < 0) continue;
        wall_error.push_back(std::abs(sample.estimate_s - sample.wall_s));
        wall.push_back(sample.wall_s);
        if (sample.p90_s >= 0) wall_within_p90.push_back(sample.wall_s <= sample.p90_s + 1e-9);
      }
    }
    MethodSummary s;
    s.degraded_episodes = degraded;
    s.failed_episodes = failed;
    s.false_finds = false_finds;
    s.unconfirmed_finds = unconfirmed;
    s.episodes = static_cast<int>(found.size());
    const double n = std::max<double>(1, static_cast<double>(found.size()));
    s.sr = Mean(found);
    s.false_find_rate = static_cast<double>(false_finds) / n;
    s.sr_ci = 1.96 * std::sqrt(s.sr * (1 - s.sr) / n);
    s.spl = Mean(spl);
    s.spl_ci = 1.96 * StdDev(spl) / std::sqrt(n);
    s.pe_mean = Mean(pe);
    s.pe_std = StdDev(pe);
    s.pe_ci = 1.96 * s.pe_std / std::sqrt(n);
    s.mean_distance_m = Mean(distance);
    s.mean_stops = Mean(stops);
    s.mean_seconds = Mean(seconds);
    if (!first_pass.empty()) s.first_pass_detection_rate = Mean(first_pass);
    s.worst_sim_offline_ratio = worst_ratio;
    if (!agree.empty()) s.first_plans_agree = Mean(agree);
    // The memory after each farm's sequence of episodes (its last), and over every episode.
    std::map<std::string, const EpisodeResult*> last_of_farm;
    std::vector<double> precision, recall, refreshes;
    for (const EpisodeResult* e : mine) {
      if (e->refresh_m >= 0) refreshes.push_back(e->refresh_m);
      if (e->memory_precision < 0 && e->memory_recall < 0) continue;
      last_of_farm[e->world] = e;
      if (e->memory_precision >= 0) precision.push_back(e->memory_precision);
      if (e->memory_recall >= 0) recall.push_back(e->memory_recall);
    }
    if (!refreshes.empty()) s.refresh_mean_m = Mean(refreshes);
    std::vector<double> spl_remembered, spl_not_remembered;
    for (const EpisodeResult* e : mine) {
      if (!e->neighbour_remembered.has_value()) continue;
      (*e->neighbour_remembered ? spl_remembered : spl_not_remembered).push_back(e->spl);
    }
    s.episodes_neighbour_remembered = static_cast<int>(spl_remembered.size());
    s.episodes_neighbour_not_remembered = static_cast<int>(spl_not_remembered.size());
    if (!spl_remembered.empty()) s.spl_neighbour_remembered = Mean(spl_remembered);
    if (!spl_not_remembered.empty()) s.spl_neighbour_not_remembered = Mean(spl_not_remembered);
    if (!last_of_farm.empty()) {
      std::vector<double> end_precision, end_recall;
      for (const auto& [world, e] : last_of_farm) {
        if (e->memory_precision >= 0) end_precision.push_back(e->memory_precision);
        if (e->memory_recall >= 0) end_recall.push_back(e->memory_recall);
      }
      s.memory_precision = Mean(end_precision);
      s.memory_recall = Mean(end_recall);
      s.memory_precision_mean = Mean(precision);
      s.memory_recall_mean = Mean(recall);
    }
    if (!left_error.empty()) {
      s.time_left_mae_s = Mean(left_error);
      s.time_left_first_mae_s = Mean(first_left_error);
      s.time_left_first_actual_s = Mean(first_left_actual);
      s.time_left_first_estimate_s = Mean(first_left_estimate);
    }
    if (!first_within_p90.empty()) s.time_left_p90_coverage = Mean(first_within_p90);
    if (!first_ratio.empty()) {
      std::sort(first_ratio.begin(), first_ratio.end());
      s.time_left_first_median_ratio = first_ratio[first_ratio.size() / 2];
    }
    if (!first_wall.empty()) {
      s.time_left_first_wall_mae_s = Mean(first_wall_error);
      s.time_left_first_wall_actual_s = Mean(first_wall);
    }
    if (!first_wall_within_p90.empty())
      s.time_left_first_wall_p90_coverage = Mean(first_wall_within_p90);
    if (!first_wall_ratio.empty()) {
      std::sort(first_wall_ratio.begin(), first_wall_ratio.end());
      s.time_left_first_wall_median_ratio = first_wall_ratio[first_wall_ratio.size() / 2];
    }
    if (!wall.empty()) {
      s.time_left_wall_mae_s = Mean(wall_error);
      s.time_left_wall_actual_s = Mean(wall);
    }
    if (!wall_within_p90.empty()) s.time_left_wall_p90_coverage = Mean(wall_within_p90);
    if (!first_expected_error.empty()) s.time_left_first_expected_error_s = Mean(first_expected_error);
    if (!first_left_actual.empty()) s.time_left_first_constant_mae_s = ConstantMae(first_left_actual);
    if (!first_wall.empty()) s.time_left_first_wall_constant_mae_s = ConstantMae(first_wall);
    s.calibration = CalibrationOf(mine);
    out[m.name()] = s;
  }
  return out;
}

absl::StatusOr<EpisodeResult> RunOfflineEpisode(const world::World& world, int trial,
                                                const std::string& start, const Method& method,
                                                Reasoner& reasoner, const OfflineOptions& options) {
  planning::InProcessPlannerFactory planners;
  absl::StatusOr<search::OfflineEpisode> walked = search::RunOfflineEpisode(
      world, trial, start, method.traits(), method.name(), reasoner, options, planners);
  if (!walked.ok()) return walked.status();
  const world::Trial& t = world.trials[static_cast<size_t>(trial)];
  EpisodeResult result{world.name, trial, start, t.target, method.name()};
  result.found = walked->found;
  result.failed = walked->failed;
  result.distance_m = walked->distance_m;
  result.shortest_m = walked->shortest_m;
  result.pe = walked->pe;
  result.spl = walked->spl;
  result.stops_visited = walked->stops_visited;
  result.seconds = walked->seconds;
  result.first_plan = walked->first_plan;
  result.belief = walked->belief;
  result.raw_belief = walked->raw_belief;
  result.calibration_episodes = options.calibration.episodes;
  result.true_waypoint = t.target_waypoint;
  return result;
}

std::vector<ChurnOp> ChurnFarm(const world::World& world, std::vector<world::Object>* farm,
                               std::vector<world::Object>* removed, double fraction,
                               uint64_t seed, int episode) {
  std::vector<ChurnOp> ops;
  if (!(fraction > 0) || world.waypoints.size() < 2) return ops;
  std::mt19937_64 rng(Mix(seed ^ Mix(Hash(world.name) + 104729 * (episode + 1))));
  std::uniform_real_distribution<double> unit(0, 1);
  std::set<std::string> targets, neighbours;
  for (size_t t = 0; t < world.trials.size(); ++t) {
    targets.insert(world.trials[t].target);
    neighbours.insert(TrialNeighbour(world, static_cast<int>(t)));
  }
  std::map<std::string, int> marker_of;
  for (const auto& [id, label] : world::MarkerLabels(world)) marker_of[label] = id;
  // A seeded place by another waypoint than `from`: 0.8-2 m from it at a random heading.
  const auto elsewhere = [&](const std::string& from, double z, ChurnOp* op) {
    const world::Waypoint* to = nullptr;
    std::uniform_int_distribution<size_t> pick(0, world.waypoints.size() - 1);
    do {
      to = &world.waypoints[pick(rng)];
    } while (to->id == from);
    const double heading = 2 * M_PI * unit(rng), reach = 0.8 + 1.2 * unit(rng);
    op->waypoint = to->id;
    op->xyz = {to->x + reach * std::cos(heading), to->y + reach * std::sin(heading), z};
  };
  int changes = static_cast<int>(std::floor(fraction * static_cast<double>(farm->size())));
  if (unit(rng) < fraction * static_cast<double>(farm->size()) - changes) ++changes;
  std::set<std::string> changed;  // each thing changes once a day
  for (int k = 0; k < changes; ++k) {
    std::map<std::string, int> count;
    for (const world::Object& o : *farm) ++count[o.label];
    std::vector<size_t> movable;
    for (size_t i = 0; i < farm->size(); ++i) {
      const world::Object& o = (*farm)[i];
      if (count[o.label] == 1 && !targets.count(o.label) && !changed.count(o.label))
        movable.push_back(i);
    }
    const double kind = unit(rng);
    if (kind >= 0.75 && !removed->empty()) {
      std::uniform_int_distribution<size_t> pick(0, removed->size() - 1);
      const size_t r = pick(rng);
      world::Object back = (*removed)[r];
      if (count.count(back.label) == 0 && !changed.count(back.label)) {
        changed.insert(back.label);
        removed->erase(removed->begin() + static_cast<long>(r));
        ChurnOp op{ChurnOp::Kind::kAdd, back.label, "", {0, 0, 0},
                   marker_of.count(back.label) ? marker_of[back.label] : -1};
        elsewhere(back.waypoint, back.z, &op);
        back.waypoint = op.waypoint;
        back.x = op.xyz[0];
        back.y = op.xyz[1];
        farm->push_back(back);
        ops.push_back(op);
        continue;
      }
    }
    if (movable.empty()) break;
    std::uniform_int_distribution<size_t> pick(0, movable.size() - 1);
    const size_t i = movable[pick(rng)];
    world::Object& o = (*farm)[i];
    changed.insert(o.label);
    ChurnOp op{ChurnOp::Kind::kMove, o.label, "", {0, 0, 0},
               marker_of.count(o.label) ? marker_of[o.label] : -1};
    if (kind >= 0.5 && kind < 0.75 && !neighbours.count(o.label)) {
      op.kind = ChurnOp::Kind::kRemove;
      removed->push_back(o);
      farm->erase(farm->begin() + static_cast<long>(i));
    } else {
      elsewhere(o.waypoint, o.z, &op);
      o.waypoint = op.waypoint;
      o.x = op.xyz[0];
      o.y = op.xyz[1];
    }
    ops.push_back(op);
  }
  return ops;
}

namespace {

constexpr double kOffTheWaypointM = 0.6;

// The object trial `trial`'s target sits beside: the nearest one at its waypoint; null if none.
const world::Object* NeighbourObject(const world::World& world, int trial) {
  const world::Trial& t = world.trials[static_cast<size_t>(trial)];
  const world::Object* neighbour = nullptr;
  double nearest = 0;
  for (const world::Object& o : world.objects) {
    if (o.waypoint != t.target_waypoint) continue;
    const double d = std::hypot(o.x - t.target_xyz[0], o.y - t.target_xyz[1]);
    if (neighbour == nullptr || d < nearest) {
      neighbour = &o;
      nearest = d;
    }
  }
  return neighbour;
}

// The one object of `label` on `farm`; null when there is none or more than one (churn moves only
// things of a label found once on the farm).
const world::Object* OnlyOneOf(const std::vector<world::Object>& farm, const std::string& label) {
  const world::Object* only = nullptr;
  for (const world::Object& o : farm) {
    if (o.label != label) continue;
    if (only != nullptr) return nullptr;
    only = &o;
  }
  return only;
}

}  // namespace

std::string TrialNeighbour(const world::World& world, int trial) {
  const world::Object* neighbour = NeighbourObject(world, trial);
  return neighbour == nullptr ? "" : neighbour->label;
}

world::Trial TrialOnChurnedFarm(const world::World& world, int trial,
                                const std::vector<world::Object>& farm_now) {
  world::Trial t = world.trials[static_cast<size_t>(trial)];
  const world::Object* neighbour = NeighbourObject(world, trial);
  if (neighbour == nullptr) return t;
  const world::Object* now = OnlyOneOf(farm_now, neighbour->label);
  if (now == nullptr || (now->x == neighbour->x && now->y == neighbour->y)) return t;
  const double dx = t.target_xyz[0] - neighbour->x, dy = t.target_xyz[1] - neighbour->y;
  // Not where the robot stands at a waypoint (it cannot see under itself; the generator keeps
  // targets 0.6 m off): on the neighbour's other side then.
  const auto under_a_robot = [&](double x, double y) {
    return std::any_of(world.waypoints.begin(), world.waypoints.end(), [&](const world::Waypoint& w) {
      return std::hypot(w.x - x, w.y - y) < kOffTheWaypointM;
    });
  };
  const double side = under_a_robot(now->x + dx, now->y + dy) ? -1.0 : 1.0;
  t.target_xyz = {now->x + side * dx, now->y + side * dy, t.target_xyz[2]};
  t.target_waypoint = now->waypoint;
  return t;
}

std::optional<bool> NeighbourRemembered(const world::World& world, int trial,
                                        const std::vector<world::Object>& farm,
                                        const std::vector<world::Object>& remembered,
                                        double radius_m) {
  const world::Object* neighbour = NeighbourObject(world, trial);
  if (neighbour == nullptr) return std::nullopt;
  const world::Object* now = OnlyOneOf(farm, neighbour->label);
  if (now == nullptr) return std::nullopt;
  return std::any_of(remembered.begin(), remembered.end(), [&](const world::Object& o) {
    return o.label == now->label && std::hypot(o.x - now->x, o.y - now->y) <= radius_m;
  });
}

MemoryScore ScoreMemory(const std::vector<world::Object>& farm,
                        const std::vector<world::Object>& remembered, double radius_m) {
  const auto near_one = [radius_m](const world::Object& a, const std::vector<world::Object>& in) {
    return std::any_of(in.begin(), in.end(), [&](const world::Object& b) {
      return b.label == a.label && std::hypot(a.x - b.x, a.y - b.y) <= radius_m;
    });
  };
  const auto named = [](const world::Object& o) {
    return absl::StrFormat("%s@%s (%.2f, %.2f)", o.label, o.waypoint, o.x, o.y);
  };
  MemoryScore score;
  for (const world::Object& r : remembered) {
    if (!near_one(r, farm)) score.wrong.push_back(named(r));
  }
  for (const world::Object& o : farm) {
    if (!near_one(o, remembered)) score.missed.push_back(named(o));
  }
  if (!remembered.empty()) {
    score.precision = static_cast<double>(remembered.size() - score.wrong.size()) /
                      static_cast<double>(remembered.size());
  }
  if (!farm.empty()) {
    score.recall = static_cast<double>(farm.size() - score.missed.size()) /
                   static_cast<double>(farm.size());
  }
  return score;
}

MemoryAccuracy MeasureMemory(const std::string& world, const std::vector<world::Object>& placed,
                             const std::vector<world::Object>& remembered) {
  MemoryAccuracy m;
  m.world = world;
  m.placed = static_cast<int>(placed.size());
  m.remembered = static_cast<int>(remembered.size());
  std::vector<double> errors;
  for (const world::Object& p : placed) {
    double best = std::numeric_limits<double>::infinity();
    for (const world::Object& r : remembered) {
      if (r.label == p.label) best = std::min(best, std::hypot(r.x - p.x, r.y - p.y));
    }
    if (best <= 1.0) {
      ++m.matched;
      errors.push_back(best);
    }
  }
  std::sort(errors.begin(), errors.end());
  if (!errors.empty()) {
    m.median_error_m = errors[errors.size() / 2];
    m.p90_error_m = errors[std::min(errors.size() - 1, errors.size() * 9 / 10)];
  }
  return m;
}

std::vector<search::CalibrationSample> CalibrationSamplesOf(const std::vector<EpisodeResult>& episodes,
                                                            const std::string& method) {
  std::vector<search::CalibrationSample> samples;
  for (const EpisodeResult& e : episodes) {
    if (e.method == method && e.found && !e.raw_belief.empty())
      samples.push_back({e.raw_belief, e.true_waypoint});
  }
  return samples;
}

namespace {

double TrueWaypointMass(const std::vector<search::Candidate>& belief, const std::string& waypoint) {
  const std::map<std::string, double> shares = search::WaypointShares(belief);
  auto it = shares.find(waypoint);
  return it == shares.end() ? 0.0 : it->second;
}

}  // namespace

std::vector<LearningPoint> LearningCurve(const std::vector<EpisodeResult>& episodes,
                                         const std::string& method,
                                         const search::BeliefCalibration& global, int block) {
  std::map<std::string, int> position;  // per farm, the method's episodes so far
  std::map<int, LearningPoint> blocks;
  for (const EpisodeResult& e : episodes) {
    if (e.method != method || e.raw_belief.empty()) continue;
    const int index = position[e.world]++;
    LearningPoint& point = blocks[index / std::max(1, block)];
    point.first_index = (index / std::max(1, block)) * std::max(1, block);
    point.last_index = std::max(point.last_index, index);
    ++point.episodes;
    point.used_mass += std::accumulate(e.belief.begin(), e.belief.end(), 0.0,
                                       [&](double sum, const auto& share) {
                                         return share.first == e.true_waypoint ? sum + share.second
                                                                               : sum;
                                       });
    point.global_mass += TrueWaypointMass(search::Calibrate(e.raw_belief, global), e.true_waypoint);
    point.learned += e.calibration_episodes > 0;
  }
  std::vector<LearningPoint> curve;
  for (auto& [b, point] : blocks) {
    point.used_mass /= point.episodes;
    point.global_mass /= point.episodes;
    curve.push_back(point);
  }
  return curve;
}

std::string ResultsJson(const Outputs& o) {
  nlohmann::ordered_json root;
  root["mode"] = o.mode;
  root["backend"] = o.backend;
  root["worlds"] = o.worlds;
  if (o.mode == "sim") {
    root["found_prior"] = o.found_prior;
    root["sim_faults"] = {{"navigation_failure_rate", o.sim_navigation_failure_rate},
                          {"image_error_rate", o.sim_image_error_rate},
                          {"false_detection_rate", o.sim_false_detection_rate}};
    if (o.sim_lookalike_rate >= 0) root["sim_faults"]["lookalike_rate"] = o.sim_lookalike_rate;
    if (o.sim_time_scale >= 0) root["sim_time_scale"] = o.sim_time_scale;
    root["episodes_priced_by_instant_times"] = EpisodesPricedByInstantTimes(o);
  }
  root["reasoning"] = {{"answers", o.reasoning_answers},
                       {"degraded", o.reasoning_degraded},
                       {"degraded_example", o.degraded_example}};
  nlohmann::ordered_json methods = nlohmann::ordered_json::object();
  for (const auto& [name, s] : Summarize(o.episodes, o.methods)) {
    methods[name] = {
        {"episodes", s.episodes},     {"sr", s.sr},         {"spl", s.spl},
        {"pe_mean", s.pe_mean},       {"pe_std", s.pe_std}, {"mean_distance_m", s.mean_distance_m},
        {"mean_stops", s.mean_stops}, {"sr_ci95", s.sr_ci}, {"spl_ci95", s.spl_ci},
        {"pe_ci95", s.pe_ci},         {"failed_episodes", s.failed_episodes}};
    methods[name]["mean_seconds"] = s.mean_seconds;
    if (o.mode == "sim") {
      methods[name]["degraded_episodes"] = s.degraded_episodes;
      methods[name]["false_find_rate"] = s.false_find_rate;
      methods[name]["false_finds"] = s.false_finds;
      methods[name]["unconfirmed_finds"] = s.unconfirmed_finds;
    }
    if (s.first_pass_detection_rate >= 0)
      methods[name]["first_pass_detection_rate"] = s.first_pass_detection_rate;
    if (s.worst_sim_offline_ratio >= 0) {
      methods[name]["worst_sim_offline_distance_ratio"] = s.worst_sim_offline_ratio;
      methods[name]["first_plans_agree_with_offline"] = s.first_plans_agree;
    }
    if (s.time_left_mae_s >= 0) {
      methods[name]["seconds_left_mae"] = s.time_left_mae_s;
      methods[name]["seconds_left_first_plan_mae"] = s.time_left_first_mae_s;
      methods[name]["seconds_left_first_plan_mean_actual"] = s.time_left_first_actual_s;
      methods[name]["seconds_left_first_plan_mean_estimate"] = s.time_left_first_estimate_s;
    }
    if (s.time_left_p90_coverage >= 0)
      methods[name]["seconds_left_p90_coverage"] = s.time_left_p90_coverage;
    if (s.time_left_first_median_ratio >= 0)
      methods[name]["seconds_left_first_plan_median_ratio"] = s.time_left_first_median_ratio;
    if (s.time_left_wall_mae_s >= 0) {
      // By the clock, every estimate (each event's against the rest of its episode).
      methods[name]["seconds_left_wall_mae"] = s.time_left_wall_mae_s;
      methods[name]["seconds_left_wall_mean_actual"] = s.time_left_wall_actual_s;
      methods[name]["seconds_left_p90_wall_coverage"] = s.time_left_wall_p90_coverage;
    }
    if (s.time_left_first_wall_p90_coverage >= 0) {
      methods[name]["seconds_left_first_plan_p90_wall_coverage"] =
          s.time_left_first_wall_p90_coverage;
      methods[name]["seconds_left_first_plan_wall_median_ratio"] =
          s.time_left_first_wall_median_ratio;
    }
    if (s.time_left_first_wall_mae_s >= 0) {
      methods[name]["seconds_left_first_plan_wall_mae"] = s.time_left_first_wall_mae_s;
      methods[name]["seconds_left_first_plan_wall_mean_actual"] = s.time_left_first_wall_actual_s;
      methods[name]["seconds_left_first_plan_wall_constant_mae"] =
          s.time_left_first_wall_constant_mae_s;
    }
    if (s.time_left_first_constant_mae_s >= 0)
      methods[name]["seconds_left_first_plan_constant_mae"] = s.time_left_first_constant_mae_s;
    if (s.time_left_first_expected_error_s >= 0)
      methods[name]["seconds_left_first_plan_expected_error"] = s.time_left_first_expected_error_s;
    if (s.memory_precision >= 0) {
      methods[name]["memory_precision"] = s.memory_precision;
      methods[name]["memory_recall"] = s.memory_recall;
      methods[name]["memory_precision_mean"] = s.memory_precision_mean;
      methods[name]["memory_recall_mean"] = s.memory_recall_mean;
    }
    if (s.episodes_neighbour_remembered + s.episodes_neighbour_not_remembered > 0) {
      // -1 for a side with no episode.
      methods[name]["spl_neighbour_remembered"] = s.spl_neighbour_remembered;
      methods[name]["spl_neighbour_not_remembered"] = s.spl_neighbour_not_remembered;
      methods[name]["episodes_neighbour_remembered"] = s.episodes_neighbour_remembered;
      methods[name]["episodes_neighbour_not_remembered"] = s.episodes_neighbour_not_remembered;
    }
    if (s.refresh_mean_m >= 0) methods[name]["refresh_distance_m"] = s.refresh_mean_m;
    if (s.calibration.episodes > 0) {
      methods[name]["calibration_ece"] = s.calibration.ece;
      methods[name]["calibration_brier"] = s.calibration.brier;
      methods[name]["true_stop_mass"] = s.calibration.true_stop_mass;
      methods[name]["true_stop_rank"] = s.calibration.true_stop_rank;
      methods[name]["top1_confidence"] = s.calibration.top1_confidence;
      methods[name]["top1_accuracy"] = s.calibration.top1_accuracy;
      nlohmann::ordered_json bins = nlohmann::ordered_json::array();
      for (const CalibrationBin& b : s.calibration.bins)
        bins.push_back({{"count", b.count}, {"mean_p", b.mean_p}, {"hit_rate", b.hit_rate}});
      methods[name]["calibration_bins"] = bins;
    }
  }
  root["methods"] = methods;
  if (o.mode == "offline") {
    root["calibration"] = {{"exponent", o.calibration.exponent}, {"mix", o.calibration.mix}};
  }
  if (o.fitted_calibration.has_value()) {
    root["fitted_calibration"] = {{"exponent", o.fitted_calibration->exponent},
                                  {"mix", o.fitted_calibration->mix},
                                  {"episodes", o.fitted_calibration->episodes}};
  }
  if (!o.learning_curve.empty()) {
    nlohmann::ordered_json curve = nlohmann::ordered_json::array();
    for (const LearningPoint& p : o.learning_curve) {
      curve.push_back({{"first_index", p.first_index},
                       {"episodes", p.episodes},
                       {"true_stop_mass", p.used_mass},
                       {"true_stop_mass_global", p.global_mass},
                       {"learned", p.learned}});
    }
    root["learn_online"] = curve;
  }
  if (!o.memory.empty()) {
    nlohmann::ordered_json memory = nlohmann::ordered_json::array();
    for (const MemoryAccuracy& m : o.memory) {
      memory.push_back({{"world", m.world},
                        {"placed", m.placed},
                        {"remembered", m.remembered},
                        {"matched", m.matched},
                        {"median_error_m", m.median_error_m},
                        {"p90_error_m", m.p90_error_m}});
    }
    root["memory"] = memory;
  }
  nlohmann::ordered_json episodes = nlohmann::ordered_json::array();
  for (const EpisodeResult& e : o.episodes) {
    episodes.push_back({{"world", e.world},
                        {"trial", e.trial},
                        {"start", e.start},
                        {"target", e.target},
                        {"target_waypoint", e.true_waypoint},  // where it was (moved, churned)
                        {"method", e.method},
                        {"found", e.found},
                        {"failed", e.failed},
                        {"distance_m", e.distance_m},
                        {"shortest_m", e.shortest_m},
                        {"pe", e.pe},
                        {"spl", e.spl},
                        {"stops_visited", e.stops_visited},
                        {"first_plan", e.first_plan}});
    if (o.mode == "sim") {
      episodes.back()["seconds"] = e.seconds;  // the simulator's clock
      episodes.back()["target_stop_searched"] = e.target_stop_searched;
      episodes.back()["false_find"] = e.false_find;
      episodes.back()["unconfirmed_finds"] = e.unconfirmed_finds;
      episodes.back()["seen_on_first_visit"] = e.seen_on_first_visit;
      episodes.back()["offline_distance_m"] = e.offline_distance_m;
      episodes.back()["offline_first_plan"] = e.offline_first_plan;
      episodes.back()["times_learned"] = e.times_learned;
      if (e.memory_precision >= 0 || e.memory_recall >= 0) {
        episodes.back()["memory_precision"] = e.memory_precision;
        episodes.back()["memory_recall"] = e.memory_recall;
        episodes.back()["memory_wrong"] = e.memory_wrong;
        episodes.back()["memory_missed"] = e.memory_missed;
      }
      if (e.neighbour_remembered.has_value())
        episodes.back()["neighbour_remembered"] = *e.neighbour_remembered;
      if (e.refresh_m >= 0) episodes.back()["refresh_distance_m"] = e.refresh_m;
      if (!e.time_left.empty()) {
        // The first estimate beside what the episode took under the time model and by the
        // clock: how the ETA converges as the robot's time model and the farm's tail are learned.
        episodes.back()["first_seconds_left"] = e.time_left[0].estimate_s;
        episodes.back()["first_seconds_left_p90"] = e.time_left[0].p90_s;
        episodes.back()["first_seconds_actual"] = e.time_left[0].actual_s;
        episodes.back()["first_wall_seconds"] = e.time_left[0].wall_s;
      }
    }
  }
  root["episodes"] = episodes;
  return root.dump(2) + "\n";
}

int EpisodesPricedByInstantTimes(const Outputs& o) {
  if (o.mode != "sim" || o.sim_time_scale != 0) return 0;
  int learned = 0;
  for (const EpisodeResult& e : o.episodes) learned += e.times_learned;
  return learned;
}

std::string InstantTimesWarning(const Outputs& o) {
  const int learned = EpisodesPricedByInstantTimes(o);
  if (learned == 0) return "";
  double fastest = 0;
  for (const EpisodeResult& e : o.episodes)
    if (e.times_learned) fastest = std::max(fastest, e.priced_walk_speed_mps);
  return absl::StrCat(learned, " of ", o.episodes.size(),
                      " episodes were priced by times the orchestrator learned from an instant "
                      "simulator (--sim-time-scale 0; walking priced at up to ",
                      absl::StrFormat("%.1f", fastest),
                      " m/s): its clock measures the computer, not the simulated robot, so the "
                      "search's order, side views and ETAs are not the robot's; run the "
                      "orchestrator with --learn_times=false (as tools/bench.sh does) or the "
                      "simulator at a time scale above 0");
}

std::string ReportMarkdown(const Outputs& o) {
  const std::map<std::string, MethodSummary> s = Summarize(o.episodes, o.methods);
  // The paper's published figures (15 trials on one farm).
  const std::map<std::string, std::string> paper_t1 = {{"losae", "0.80 / 0.67"},
                                                       {"room_search", "0.73 / 0.51"}};
  const std::map<std::string, std::string> paper_t2 = {{"losae", "0.84 (0.27)"},
                                                       {"room_search", "0.72 (0.33)"},
                                                       {"hottest_object", "0.21 (0.32)"},
                                                       {"hottest_waypoint", "0.19 (0.41)"}};
  std::string md =
      absl::StrCat("# Evaluation — ", o.mode, " mode, ", o.backend,
                   " reasoning\n\nWorlds: ", absl::StrJoin(o.worlds, ", "), "; ", o.episodes.size(),
                   " episodes. Figures are means over "
                   "episodes with a 95 % confidence interval (±).\n\n");
  absl::StrAppend(
      &md, "Reasoning answered ", o.reasoning_answers, " of the harness's queries; ",
      o.reasoning_degraded, " came back degraded",
      o.degraded_example.empty() ? "" : absl::StrCat(" (first: ", o.degraded_example, ")"),
      ".\n\n");
  if (o.mode == "sim") {
    int degraded = 0;
    for (const EpisodeResult& e : o.episodes) degraded += e.degraded;
    absl::StrAppend(&md, degraded, " of ", o.episodes.size(),
                    " episodes were marked degraded by the orchestrator.\n\n");
    if (const std::string warning = InstantTimesWarning(o); !warning.empty())
      absl::StrAppend(&md, "**", warning, "**\n\n");
    absl::StrAppend(&md, o.found_prior
                             ? "The found prior was on (--found-prior): an episode may learn where "
                               "the target lay from the episodes before it.\n\n"
                             : "The found prior was off: no episode learns from the ones before "
                               "it.\n\n");
  }
  absl::StrAppend(&md, "## Table 1 — success rate and SPL on the (simulated) robot\n\n");
  if (o.mode != "sim") {
    absl::StrAppend(&md,
                    "Offline mode walks plans on the graph; run `--mode sim` for Table 1.\n\n");
  } else {
    absl::StrAppend(&md,
                    "| method | episodes | SR | SPL | PE | first-pass detection | worst sim / "
                    "offline distance | first plan as offline | paper (SR / SPL) "
                    "|\n|---|---|---|---|---|---|---|---|---|\n");
    for (const Method& m : o.methods) {
      const MethodSummary& x = s.at(m.name());
      absl::StrAppend(
          &md,
          absl::StrFormat(
              "| %s | %d | %.2f ± %.2f | %.2f ± %.2f | %.2f ± %.2f | %s | %s | %s | "
              "%s |\n",
              m.name(), x.episodes, x.sr, x.sr_ci, x.spl, x.spl_ci, x.pe_mean, x.pe_ci,
              x.first_pass_detection_rate >= 0
                  ? absl::StrFormat("%.2f", x.first_pass_detection_rate)
                  : "—",
              x.worst_sim_offline_ratio >= 0 ? absl::StrFormat("%.2f", x.worst_sim_offline_ratio)
                                             : "—",
              x.first_plans_agree >= 0 ? absl::StrFormat("%.0f %%", 100 * x.first_plans_agree)
                                       : "—",
              !m.replan && paper_t1.count(m.objective) ? paper_t1.at(m.objective) : "—"));
    }
    absl::StrAppend(&md, "\n");
    if (std::any_of(o.methods.begin(), o.methods.end(), [](const Method& m) { return m.robots > 1; })) {
      // A fleet's search beside the same search by one robot, on the same staged trials.
      absl::StrAppend(&md,
                      "## A fleet — time to find\n\nThe simulator's clock (walking, and "
                      "`--look_seconds` per hand image) of the robot that found the target; the "
                      "same trials searched by one robot and by the fleet (losae-fleet).\n\n"
                      "| method | robots | episodes | SR | mean time | × one robot | mean distance "
                      "(all robots) |\n|---|---|---|---|---|---|---|\n");
      for (const Method& m : o.methods) {
        const MethodSummary& x = s.at(m.name());
        std::string ratio = "—";
        for (const Method& alone : o.methods) {
          if (alone.robots != 1 || alone.objective != m.objective || alone.replan != m.replan ||
              alone.belief != m.belief || m.robots == 1)
            continue;
          const double one = s.at(alone.name()).mean_seconds;
          if (one > 0) ratio = absl::StrFormat("%.2f", x.mean_seconds / one);
        }
        absl::StrAppend(&md, absl::StrFormat("| %s | %d | %d | %.2f | %.0f s | %s | %.1f m |\n",
                                             m.name(), m.robots, x.episodes, x.sr,
                                             x.mean_seconds, ratio, x.mean_distance_m));
      }
      absl::StrAppend(&md, "\n");
    }
    absl::StrAppend(&md,
                    "Time left (`EpisodeEvent.seconds_left`, the median, and `seconds_left_p90`) "
                    "against what each episode then took under the same time model (walk at the "
                    "walking speed, each searched stop's looks) and by the clock:\n\n| method | "
                    "MAE, every event | MAE, first plan | first plan: estimated (mean) | actual "
                    "(mean) | estimate / actual (median) | actual ≤ p90 | MAE by the clock "
                    "(mean actual) |\n|---|---|---|---|---|---|---|---|\n");
    const auto share = [](double x) {
      return x >= 0 ? absl::StrFormat("%.0f %%", 100 * x) : std::string("—");
    };
    for (const Method& m : o.methods) {
      const MethodSummary& x = s.at(m.name());
      if (x.time_left_mae_s < 0) continue;
      absl::StrAppend(
          &md, absl::StrFormat(
                   "| %s | %.1f s | %.1f s | %.1f s | %.1f s | %s | %s | %s |\n", m.name(),
                   x.time_left_mae_s, x.time_left_first_mae_s, x.time_left_first_estimate_s,
                   x.time_left_first_actual_s,
                   x.time_left_first_median_ratio >= 0
                       ? absl::StrFormat("%.2f", x.time_left_first_median_ratio)
                       : "—",
                   share(x.time_left_p90_coverage),
                   x.time_left_first_wall_mae_s >= 0
                       ? absl::StrFormat("%.1f s (%.1f s)", x.time_left_first_wall_mae_s,
                                         x.time_left_first_wall_actual_s)
                       : "—"));
    }
    absl::StrAppend(&md,
                    "\nBy the clock (what a worker waits), first plan and every estimate:\n\n| "
                    "method | first: MAE (mean actual) | first: estimate / actual (median) | "
                    "first: actual ≤ p90 | every: MAE (mean actual) | every: actual ≤ p90 "
                    "|\n|---|---|---|---|---|---|\n");
    for (const Method& m : o.methods) {
      const MethodSummary& x = s.at(m.name());
      if (x.time_left_first_wall_mae_s < 0) continue;
      absl::StrAppend(
          &md, absl::StrFormat(
                   "| %s | %.1f s (%.1f s) | %s | %s | %s | %s |\n", m.name(),
                   x.time_left_first_wall_mae_s, x.time_left_first_wall_actual_s,
                   x.time_left_first_wall_median_ratio >= 0
                       ? absl::StrFormat("%.2f", x.time_left_first_wall_median_ratio)
                       : "—",
                   share(x.time_left_first_wall_p90_coverage),
                   x.time_left_wall_mae_s >= 0
                       ? absl::StrFormat("%.1f s (%.1f s)", x.time_left_wall_mae_s,
                                         x.time_left_wall_actual_s)
                       : "—",
                   share(x.time_left_wall_p90_coverage)));
    }
    absl::StrAppend(&md,
                    "\nHow close a first estimate can be: the error its own distribution expected "
                    "(mean over episodes), and the MAE of the best single figure for every "
                    "episode (the median of what they took), under the time model and by the "
                    "clock:\n\n| method | first: MAE | expected by its distribution | one figure "
                    "for all | by the clock: MAE | one figure for all |\n|---|---|---|---|---|---|\n");
    const auto seconds = [](double x) {
      return x >= 0 ? absl::StrFormat("%.1f s", x) : std::string("—");
    };
    for (const Method& m : o.methods) {
      const MethodSummary& x = s.at(m.name());
      if (x.time_left_mae_s < 0) continue;
      absl::StrAppend(&md, absl::StrFormat("| %s | %s | %s | %s | %s | %s |\n", m.name(),
                                           seconds(x.time_left_first_mae_s),
                                           seconds(x.time_left_first_expected_error_s),
                                           seconds(x.time_left_first_constant_mae_s),
                                           seconds(x.time_left_first_wall_mae_s),
                                           seconds(x.time_left_first_wall_constant_mae_s)));
    }
    absl::StrAppend(&md, "\n");
  }
  absl::StrAppend(
      &md,
      "## Table 2 — path efficiency\n\n| method | episodes | PE mean (std) | 95 % CI | found | "
      "mean distance | mean stops | mean time | paper PE "
      "|\n|---|---|---|---|---|---|---|---|---|\n");
  for (const Method& m : o.methods) {
    const MethodSummary& x = s.at(m.name());
    absl::StrAppend(
        &md,
        absl::StrFormat("| %s | %d | %.2f (%.2f) | ± %.2f | %.0f %% | %.1f m | %.1f | %s | %s |\n",
                        m.name(), x.episodes, x.pe_mean, x.pe_std, x.pe_ci, 100 * x.sr,
                        x.mean_distance_m, x.mean_stops,
                        absl::StrFormat("%.0f s", x.mean_seconds),
                        !m.replan && paper_t2.count(m.objective) ? paper_t2.at(m.objective) : "—"));
  }
  // Each method between the two references: no semantics (uniform) and perfect semantics (oracle).
  if (s.count("uniform") || s.count("oracle")) {
    absl::StrAppend(&md,
                    "\n## Beside the references\n\n| method | PE | − uniform | share of the way "
                    "from uniform to oracle |\n|---|---|---|---|\n");
    const double uniform = s.count("uniform") ? s.at("uniform").pe_mean : NAN;
    const double oracle = s.count("oracle") ? s.at("oracle").pe_mean : NAN;
    for (const Method& m : o.methods) {
      const double pe = s.at(m.name()).pe_mean;
      absl::StrAppend(
          &md, absl::StrFormat(
                   "| %s | %.2f | %+.2f | %s |\n", m.name(), pe, pe - uniform,
                   std::isfinite(oracle - uniform) && oracle - uniform > 1e-9
                       ? absl::StrFormat("%.0f %%", 100 * (pe - uniform) / (oracle - uniform))
                       : "—"));
    }
  }
  // Whether the beliefs mean what they say.
  bool calibrated = false;
  for (const Method& m : o.methods) calibrated |= s.at(m.name()).calibration.episodes > 0;
  if (calibrated) {
    absl::StrAppend(
        &md,
        "\n## Calibration of the belief\n\nThe belief each search started from (per waypoint) "
        "against where the target really was: the mass on the true waypoint, its rank (1 = the "
        "likeliest), the Brier score and the expected calibration error over 10 bins "
        "(`calibration.png` is the reliability diagram), and the likeliest waypoint's mean p "
        "against how often the target was there.\n\n| method | episodes | mass on the true "
        "waypoint | its rank | Brier | ECE | top-1 p | top-1 right |\n"
        "|---|---|---|---|---|---|---|---|\n");
    for (const Method& m : o.methods) {
      const Calibration& c = s.at(m.name()).calibration;
      if (c.episodes == 0) continue;
      absl::StrAppend(&md, absl::StrFormat("| %s | %d | %.3f | %.2f | %.3f | %.3f | %.3f | %.3f |\n",
                                           m.name(), c.episodes, c.true_stop_mass,
                                           c.true_stop_rank, c.brier, c.ece, c.top1_confidence,
                                           c.top1_accuracy));
    }
  }
  if (o.fitted_calibration.has_value()) {
    absl::StrAppend(&md, absl::StrFormat(
                             "\nFitted calibration (`--fit-calibration`, the default's %d found "
                             "episodes): exponent %.2f, mix %.3f.\n",
                             o.fitted_calibration->episodes, o.fitted_calibration->exponent,
                             o.fitted_calibration->mix));
  }
  if (!o.learning_curve.empty()) {
    absl::StrAppend(
        &md,
        "\n## Learning the calibration online\n\nEach farm's episodes in order; each used the "
        "calibration fitted on the farm's earlier trials (once enough were found), else the "
        "global one. The default's mass on the true waypoint, per block of a farm's episodes "
        "(averaged over farms):\n\n| episodes | n | with what it learned | global only | "
        "learned |\n|---|---|---|---|---|\n");
    for (const LearningPoint& p : o.learning_curve) {
      absl::StrAppend(&md, absl::StrFormat("| %d–%d | %d | %.3f | %.3f | %d |\n", p.first_index + 1,
                                           p.last_index + 1, p.episodes, p.used_mass,
                                           p.global_mass, p.learned));
    }
  }
  // The paper's ordering: LOSAE > Room Search > Hottest Object, Hottest Waypoint.
  auto pe = [&](const char* name) { return s.count(name) ? s.at(name).pe_mean : NAN; };
  absl::StrAppend(&md, "\n## The paper's ordering\n\n");
  if (s.count("losae") && s.count("room_search") && s.count("hottest_object") &&
      s.count("hottest_waypoint")) {
    const bool first = pe("losae") > pe("room_search");
    const bool second = pe("room_search") > std::max(pe("hottest_object"), pe("hottest_waypoint"));
    absl::StrAppend(
        &md, absl::StrFormat(
                 "LOSAE > Room Search: %s (%.2f vs %.2f). Room Search > both Hottest baselines: %s "
                 "(%.2f vs %.2f, %.2f).\n",
                 first ? "holds" : "does not hold", pe("losae"), pe("room_search"),
                 second ? "holds" : "does not hold", pe("room_search"), pe("hottest_object"),
                 pe("hottest_waypoint")));
  } else {
    absl::StrAppend(&md, "Not every method of the paper was run.\n");
  }
  if (s.count("expected_distance") && s.count("losae")) {
    absl::StrAppend(&md, absl::StrFormat("\n`expected_distance` %.2f vs `losae` %.2f.\n",
                                         pe("expected_distance"), pe("losae")));
  }
  for (const Method& m : o.methods) {
    if (!m.replan || !s.count(m.objective)) continue;
    absl::StrAppend(&md,
                    absl::StrFormat("`%s` %.2f vs `%s` %.2f.\n", m.name(), s.at(m.name()).pe_mean,
                                    m.objective, s.at(m.objective).pe_mean));
  }
  if (!o.memory.empty()) {
    absl::StrAppend(&md,
                    "\n## What exploration remembered\n\nEach placed object against the nearest "
                    "remembered one of its label (horizontal distance, in the map frame).\n\n"
                    "| farm | placed | remembered | matched within 1 m | median error | 90th "
                    "percentile |\n|---|---|---|---|---|---|\n");
    for (const MemoryAccuracy& m : o.memory) {
      absl::StrAppend(
          &md, absl::StrFormat("| %s | %d | %d | %d | %.3f m | %.3f m |\n", m.world, m.placed,
                               m.remembered, m.matched, m.median_error_m, m.p90_error_m));
    }
  }
  return md;
}

namespace {

void BarChart(const std::string& path, const std::string& title,
              const std::vector<std::string>& names, const std::vector<double>& values,
              const std::vector<double>& errors) {
  const int width = 120 + 110 * static_cast<int>(names.size()), height = 420, base = 340, top = 60;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(image, title, cv::Point(20, 30), cv::FONT_HERSHEY_SIMPLEX, 0.7,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  cv::line(image, cv::Point(60, base), cv::Point(width - 20, base), cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    const int y = base - (base - top) * k / 4;
    cv::line(image, cv::Point(55, y), cv::Point(width - 20, y), cv::Scalar(225, 225, 225), 1);
    cv::putText(image, absl::StrFormat("%.2f", k / 4.0), cv::Point(15, y + 4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  }
  for (size_t i = 0; i < names.size(); ++i) {
    const int x = 80 + 110 * static_cast<int>(i);
    const int y = base - static_cast<int>((base - top) * std::clamp(values[i], 0.0, 1.0));
    cv::rectangle(image, cv::Point(x, y), cv::Point(x + 70, base), cv::Scalar(200, 140, 60),
                  cv::FILLED);
    const int e = static_cast<int>((base - top) * errors[i]);
    cv::line(image, cv::Point(x + 35, y - e), cv::Point(x + 35, y + e), cv::Scalar(0, 0, 0), 2);
    cv::line(image, cv::Point(x + 25, y - e), cv::Point(x + 45, y - e), cv::Scalar(0, 0, 0), 2);
    cv::line(image, cv::Point(x + 25, y + e), cv::Point(x + 45, y + e), cv::Scalar(0, 0, 0), 2);
    cv::putText(image, absl::StrFormat("%.2f", values[i]), cv::Point(x + 15, y - e - 8),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    std::string label = names[i];
    if (label.size() > 16) label = label.substr(0, 16);
    cv::putText(image, label, cv::Point(x - 5, base + 20 + 16 * static_cast<int>(i % 2)),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  cv::imwrite(path, image);
}

// Each method's bins (mean p against how often it held), beside the diagonal of a perfectly
// calibrated belief; a dot's size grows with its bin's count.
bool ReliabilityDiagram(const std::string& path,
                        const std::vector<std::pair<std::string, Calibration>>& methods,
                        const std::vector<cv::Scalar>& colours) {
  const int side = 400, left = 70, top = 50;
  cv::Mat image(top + side + 60 + 18 * static_cast<int>((methods.size() + 2) / 3), left + side + 40,
                CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(image, "Reliability: belief p against how often it held", cv::Point(20, 30),
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  auto at = [&](double p, double q) {
    return cv::Point(left + static_cast<int>(side * std::clamp(p, 0.0, 1.0)),
                     top + side - static_cast<int>(side * std::clamp(q, 0.0, 1.0)));
  };
  for (int k = 0; k <= 4; ++k) {
    cv::line(image, at(k / 4.0, 0), at(k / 4.0, 1), cv::Scalar(230, 230, 230), 1);
    cv::line(image, at(0, k / 4.0), at(1, k / 4.0), cv::Scalar(230, 230, 230), 1);
    cv::putText(image, absl::StrFormat("%.2f", k / 4.0), at(0, k / 4.0) + cv::Point(-45, 4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
    cv::putText(image, absl::StrFormat("%.2f", k / 4.0), at(k / 4.0, 0) + cv::Point(-12, 18),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  }
  cv::line(image, at(0, 0), at(1, 1), cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  cv::rectangle(image, at(0, 1), at(1, 0), cv::Scalar(0, 0, 0), 1);
  for (size_t m = 0; m < methods.size(); ++m) {
    const cv::Scalar& colour = colours[m % colours.size()];
    std::vector<cv::Point> line;
    for (const CalibrationBin& b : methods[m].second.bins) {
      if (b.count == 0) continue;
      line.push_back(at(b.mean_p, b.hit_rate));
      cv::circle(image, line.back(),
                 2 + static_cast<int>(std::min(6.0, std::log2(1.0 + b.count))), colour,
                 cv::FILLED, cv::LINE_AA);
    }
    cv::polylines(image, line, false, colour, 1, cv::LINE_AA);
    cv::putText(image,
                absl::StrFormat("%s (ECE %.3f)", methods[m].first, methods[m].second.ece),
                cv::Point(20 + 150 * static_cast<int>(m % 3),
                          top + side + 45 + 18 * static_cast<int>(m / 3)),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
  }
  return cv::imwrite(path, image);
}

}  // namespace

absl::Status WritePlots(const Outputs& o, const std::string& dir) {
  const std::map<std::string, MethodSummary> s = Summarize(o.episodes, o.methods);
  std::vector<std::string> names;
  std::vector<double> pe, pe_ci, spl, spl_ci;
  for (const Method& m : o.methods) {
    names.push_back(m.name());
    pe.push_back(s.at(m.name()).pe_mean);
    pe_ci.push_back(s.at(m.name()).pe_ci);
    spl.push_back(s.at(m.name()).spl);
    spl_ci.push_back(s.at(m.name()).spl_ci);
  }
  BarChart(dir + "/pe.png", "Path efficiency per method (mean, 95% CI)", names, pe, pe_ci);
  BarChart(dir + "/spl.png", "SPL per method (mean, 95% CI)", names, spl, spl_ci);
  // Per trial: each method's mean PE over the starts, one line per method.
  std::vector<std::pair<std::string, int>> trials;
  for (const EpisodeResult& e : o.episodes) {
    if (std::find(trials.begin(), trials.end(), std::make_pair(e.world, e.trial)) == trials.end())
      trials.push_back({e.world, e.trial});
  }
  const int width = 120 + 40 * static_cast<int>(trials.size()), height = 440, base = 360, top = 50;
  cv::Mat image(height, std::max(width, 600), CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(image, "Mean PE per trial and method", cv::Point(20, 30), cv::FONT_HERSHEY_SIMPLEX,
              0.7, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  const std::vector<cv::Scalar> colours = {{200, 120, 40}, {40, 160, 40}, {40, 40, 200},
                                           {160, 40, 160}, {0, 160, 200}, {120, 120, 120},
                                           {0, 90, 160},   {160, 120, 0}};
  for (size_t m = 0; m < o.methods.size(); ++m) {
    std::vector<cv::Point> line;
    for (size_t t = 0; t < trials.size(); ++t) {
      std::vector<double> v;
      for (const EpisodeResult& e : o.episodes) {
        if (e.method == o.methods[m].name() && e.world == trials[t].first &&
            e.trial == trials[t].second)
          v.push_back(e.pe);
      }
      line.push_back(cv::Point(80 + 40 * static_cast<int>(t),
                               base - static_cast<int>((base - top) * Mean(v))));
    }
    cv::polylines(image, line, false, colours[m % colours.size()], 2, cv::LINE_AA);
    for (const cv::Point& p : line)
      cv::circle(image, p, 3, colours[m % colours.size()], cv::FILLED);
    cv::putText(
        image, o.methods[m].name(),
        cv::Point(20 + 150 * static_cast<int>(m % 4), height - 40 + 18 * static_cast<int>(m / 4)),
        cv::FONT_HERSHEY_SIMPLEX, 0.45, colours[m % colours.size()], 1, cv::LINE_AA);
  }
  cv::line(image, cv::Point(60, base), cv::Point(image.cols - 20, base), cv::Scalar(0, 0, 0), 1);
  for (size_t t = 0; t < trials.size(); ++t) {
    cv::putText(image, std::to_string(trials[t].second),
                cv::Point(75 + 40 * static_cast<int>(t), base + 18), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  if (!cv::imwrite(dir + "/per_trial.png", image))
    return absl::UnavailableError(absl::StrCat("cannot write into ", dir));
  std::vector<std::pair<std::string, Calibration>> calibrations;
  for (const Method& m : o.methods) {
    if (s.at(m.name()).calibration.episodes > 0)
      calibrations.push_back({m.name(), s.at(m.name()).calibration});
  }
  if (!calibrations.empty() &&
      !ReliabilityDiagram(dir + "/calibration.png", calibrations, colours)) {
    return absl::UnavailableError(absl::StrCat("cannot write into ", dir));
  }
  return absl::OkStatus();
}

}  // namespace losae::eval
