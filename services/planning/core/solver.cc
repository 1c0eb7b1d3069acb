#include "services/planning/core/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace losae::planning {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Costs within this of each other are ties, broken towards the lower stop index (waypoint id).
constexpr double kTieTolerance = 1e-12;

Solution Finish(const Instance& instance, const RouteObjective& objective, std::vector<int> order,
                bool optimal, absl::string_view solver) {
  Solution solution;
  solution.cost = EvaluateOrder(instance, objective, order);
  solution.order = std::move(order);
  solution.optimal = optimal;
  solution.solver = std::string(solver);
  return solution;
}

// The paper's method: score every permutation, keep the cheapest. The first cheapest in
// lexicographic order wins, so ties go to lower stop indices (lower waypoint ids).
class PermutationSolver final : public Solver {
 public:
  absl::string_view name() const override { return "permutation"; }
  absl::StatusOr<Solution> Solve(const Instance& instance, const RouteObjective& objective,
                                 const SolverOptions& options) const override {
    if (instance.n > options.permutation_max_stops) {
      return absl::InvalidArgumentError(
          absl::StrCat("solver \"permutation\" refuses ", instance.n, " stops (limit ",
                       options.permutation_max_stops, "): it scores all n! orders (", instance.n,
                       "! is too many); use \"exact\" or \"heuristic\""));
    }
    std::vector<int> order(static_cast<size_t>(instance.n));
    std::iota(order.begin(), order.end(), 0);
    std::vector<int> best = order;
    double best_cost = EvaluateOrder(instance, objective, order);
    while (std::next_permutation(order.begin(), order.end())) {
      const double cost = EvaluateOrder(instance, objective, order);
      if (cost < best_cost - kTieTolerance) {
        best_cost = cost;
        best = order;
      }
    }
    return Finish(instance, objective, std::move(best), true, name());
  }
};

// Dynamic programming over (visited set, current stop): O(2^n · n²) time, O(2^n · n) memory.
// Exact because a leg's price depends on the prefix only through the visited set (its size and
// probability mass). It computes the cost-to-go of each state, so the optimal order can be read
// forward from the start taking the lowest stop index among ties: the lexicographically first
// optimal order, the same one the permutation solver returns.
class ExactSolver final : public Solver {
 public:
  absl::string_view name() const override { return "exact"; }
  absl::StatusOr<Solution> Solve(const Instance& instance, const RouteObjective& objective,
                                 const SolverOptions& options) const override {
    const int n = instance.n;
    if (n > options.exact_max_stops) {
      return absl::InvalidArgumentError(absl::StrCat("solver \"exact\" refuses ", n,
                                                     " stops (limit ", options.exact_max_stops,
                                                     "); use \"heuristic\" or \"auto\""));
    }
    if (n > 30 || ExactSolverBytes(n) > options.exact_max_memory_bytes) {
      return absl::InvalidArgumentError(
          absl::StrCat("solver \"exact\" would need ", ExactSolverBytes(n) >> 20, " MiB for ", n,
                       " stops (limit ", options.exact_max_memory_bytes >> 20, " MiB)"));
    }
    if (n == 0) return Finish(instance, objective, {}, true, name());

    const size_t sets = size_t{1} << n;
    const size_t full = sets - 1;
    const size_t width = static_cast<size_t>(n);
    std::vector<double> mass(sets, 0.0);
    for (size_t set = 1; set < sets; ++set) {
      const int low = __builtin_ctzll(set);
      mass[set] = mass[set & (set - 1)] + instance.score[static_cast<size_t>(low)];
    }
    // to_go[set * n + j]: cheapest cost of visiting the stops outside `set`, standing at j ∈ set.
    std::vector<double> to_go(sets * width, kInfinity);
    std::vector<int8_t> next(sets * width, -1);
    for (size_t j = 0; j < width; ++j) to_go[full * width + j] = 0.0;
    for (size_t set = full - 1; set >= 1; --set) {
      const int visited = __builtin_popcountll(set);
      double* here = &to_go[set * width];
      int8_t* choice = &next[set * width];
      for (size_t missing = full & ~set; missing != 0; missing &= missing - 1) {
        const int k = __builtin_ctzll(missing);
        const LegTerms terms =
            objective.Terms(instance.score[static_cast<size_t>(k)], visited, mass[set]);
        const double rest =
            to_go[(set | (size_t{1} << k)) * width + static_cast<size_t>(k)] + terms.constant;
        for (size_t members = set; members != 0; members &= members - 1) {
          const int j = __builtin_ctzll(members);
          const double candidate = rest + terms.distance_weight * instance.Distance(j, k);
          if (candidate < here[j] - kTieTolerance) {
            here[j] = candidate;
            choice[j] = static_cast<int8_t>(k);
          }
        }
      }
    }
    int current = -1;
    double best = kInfinity;
    for (int k = 0; k < n; ++k) {
      const double candidate = objective.LegCost(instance.start_distance[static_cast<size_t>(k)],
                                                 instance.score[static_cast<size_t>(k)], 0, 0.0) +
                               to_go[(size_t{1} << k) * width + static_cast<size_t>(k)];
      if (candidate < best - kTieTolerance) {
        best = candidate;
        current = k;
      }
    }
    std::vector<int> order;
    order.reserve(width);
    for (size_t set = size_t{1} << current; current >= 0;) {
      order.push_back(current);
      if (set == full) break;
      current = next[set * width + static_cast<size_t>(current)];
      set |= size_t{1} << current;
    }
    return Finish(instance, objective, std::move(order), true, name());
  }
};

// Best of several constructions, then variable-neighbourhood local search (or-opt with and without
// reversal, 2-opt, swap), then seeded perturbation rounds (iterated local search) until
// `heuristic_patience` rounds bring no improvement or the work budget is spent. The budget counts
// leg evaluations, not seconds, so a seed gives the same plan on any machine; the time budget is
// only a safety cap on top.
class HeuristicSolver final : public Solver {
 public:
  absl::string_view name() const override { return "heuristic"; }
  absl::StatusOr<Solution> Solve(const Instance& instance, const RouteObjective& objective,
                                 const SolverOptions& options) const override {
    Search search(instance, objective, options);
    return Finish(instance, objective, search.Run(), false, name());
  }

 private:
  // Leg evaluations per millisecond of budget: a conservative rate for one core of this class of
  // machine, so that the work budget, not the clock, normally ends the search.
  static constexpr double kLegsPerMillisecond = 120000;

  class Search {
   public:
    Search(const Instance& instance, const RouteObjective& objective, const SolverOptions& options)
        : instance_(instance),
          objective_(objective),
          options_(options),
          deadline_(std::chrono::steady_clock::now() +
                    std::chrono::milliseconds(options.time_budget_ms)),
          work_budget_(kLegsPerMillisecond * options.time_budget_ms),
          stop_at_deadline_(options.stop_at_deadline),
          rng_(options.seed) {}

    std::vector<int> Run() {
      const int n = instance_.n;
      if (n <= 1) {
        std::vector<int> order(static_cast<size_t>(n));
        std::iota(order.begin(), order.end(), 0);
        return order;
      }
      std::vector<int> best = BestConstruction();
      double best_cost = LocalSearch(best);
      std::vector<int> current = best;
      double current_cost = best_cost;
      for (int idle = 0; idle < options_.heuristic_patience && !Exhausted(); ++idle) {
        std::vector<int> candidate = current;
        Perturb(candidate);
        const double cost = LocalSearch(candidate);
        if (cost < current_cost - kTieTolerance) {
          current = candidate;
          current_cost = cost;
          if (cost < best_cost - kTieTolerance) {
            best = current;
            best_cost = cost;
            idle = -1;
          }
        }
      }
      return best;
    }

   private:
    bool Exhausted() {
      if (work_ >= work_budget_) return true;
      if (stop_at_deadline_ && ++clock_checks_ % 64 == 0 &&
          std::chrono::steady_clock::now() >= deadline_) {
        work_budget_ = work_;  // out of time: stop everywhere from now on
        return true;
      }
      return false;
    }

    double Leg(int from, int to) const {
      return from < 0 ? instance_.start_distance[static_cast<size_t>(to)]
                      : instance_.Distance(from, to);
    }
    double Score(int stop) const { return instance_.score[static_cast<size_t>(stop)]; }

    // Greedy by cheapest next leg, greedy by score per metre, and by score alone.
    std::vector<int> BestConstruction() {
      const int n = instance_.n;
      std::vector<std::function<double(int, int, int, double)>> rules = {
          [&](int from, int to, int count, double mass) {
            return objective_.LegCost(Leg(from, to), Score(to), count, mass);
          },
          [&](int from, int to, int, double) { return -Score(to) / (Leg(from, to) + 1e-3); },
          [&](int, int to, int, double) { return -Score(to); },
      };
      std::vector<int> best;
      double best_cost = kInfinity;
      for (const auto& rule : rules) {
        std::vector<int> order;
        std::vector<bool> used(static_cast<size_t>(n), false);
        int from = -1;
        double mass = 0;
        for (int step = 0; step < n; ++step) {
          int pick = -1;
          double pick_value = kInfinity;
          for (int to = 0; to < n; ++to) {
            if (used[static_cast<size_t>(to)]) continue;
            const double value = rule(from, to, step, mass);
            if (value < pick_value - kTieTolerance) {
              pick_value = value;
              pick = to;
            }
          }
          used[static_cast<size_t>(pick)] = true;
          order.push_back(pick);
          mass += Score(pick);
          from = pick;
        }
        work_ += static_cast<double>(n) * n;
        const double cost = EvaluateOrder(instance_, objective_, order);
        if (cost < best_cost - kTieTolerance) {
          best_cost = cost;
          best = std::move(order);
        }
      }
      return best;
    }

    // Per-position leg costs of `order` and their prefix sums, so that a move is priced by
    // re-evaluating only the window it changes: after the window the stops are the same and have
    // the same prefix (count and mass), so only the leg entering the tail changes.
    void Index(const std::vector<int>& order) {
      const size_t n = order.size();
      prefix_cost_.assign(n + 1, 0.0);
      mass_before_.assign(n + 1, 0.0);
      for (size_t k = 0; k < n; ++k) {
        const int previous = k == 0 ? -1 : order[k - 1];
        prefix_cost_[k + 1] =
            prefix_cost_[k] + objective_.LegCost(Leg(previous, order[k]), Score(order[k]),
                                                 static_cast<int>(k), mass_before_[k]);
        mass_before_[k + 1] = mass_before_[k] + Score(order[k]);
      }
      work_ += static_cast<double>(n);
    }

    // Cost of `order` with positions [p, p + window.size()) replaced by `window`.
    double CostWith(const std::vector<int>& order, size_t p, const std::vector<int>& window) {
      const size_t n = order.size();
      const size_t end = p + window.size();
      double cost = prefix_cost_[p];
      double mass = mass_before_[p];
      int previous = p == 0 ? -1 : order[p - 1];
      for (size_t k = 0; k < window.size(); ++k) {
        const int stop = window[k];
        cost += objective_.LegCost(Leg(previous, stop), Score(stop), static_cast<int>(p + k), mass);
        mass += Score(stop);
        previous = stop;
      }
      if (end < n) {
        const int next = order[end];
        cost += objective_.LegCost(Leg(previous, next), Score(next), static_cast<int>(end),
                                   mass_before_[end]);
        cost += prefix_cost_[n] - prefix_cost_[end + 1];
      }
      work_ += static_cast<double>(window.size() + 1);
      return cost;
    }

    // Tries a move; applies it and re-indexes when it improves.
    bool TryWindow(std::vector<int>& order, size_t p, const std::vector<int>& window,
                   double& cost) {
      const double candidate = CostWith(order, p, window);
      if (candidate >= cost - kTieTolerance) return false;
      std::copy(window.begin(), window.end(), order.begin() + static_cast<long>(p));
      cost = candidate;
      Index(order);
      return true;
    }

    double LocalSearch(std::vector<int>& order) {
      Index(order);
      double cost = prefix_cost_[order.size()];
      const size_t n = order.size();
      std::vector<int> window;
      bool improved = true;
      while (improved && !Exhausted()) {
        improved = false;
        // or-opt: move a segment of 1..3 stops to another place, as it is or reversed.
        for (size_t length = 1; length <= 3; ++length) {
          for (size_t i = 0; i + length <= n; ++i) {
            for (size_t t = 0; t + length <= n; ++t) {
              if (t == i) continue;
              for (int reversed = 0; reversed < (length > 1 ? 2 : 1); ++reversed) {
                window.clear();
                const size_t lo = std::min(i, t);
                auto segment = [&] {
                  if (reversed) {
                    for (size_t k = length; k-- > 0;) window.push_back(order[i + k]);
                  } else {
                    for (size_t k = 0; k < length; ++k) window.push_back(order[i + k]);
                  }
                };
                if (t < i) {
                  segment();
                  for (size_t k = t; k < i; ++k) window.push_back(order[k]);
                } else {
                  for (size_t k = i + length; k < t + length; ++k) window.push_back(order[k]);
                  segment();
                }
                improved |= TryWindow(order, lo, window, cost);
              }
            }
            if (Exhausted()) return cost;
          }
        }
        // 2-opt: reverse a stretch.
        for (size_t i = 0; i + 1 < n; ++i) {
          for (size_t j = i + 1; j < n; ++j) {
            window.assign(order.rbegin() + static_cast<long>(n - 1 - j),
                          order.rbegin() + static_cast<long>(n - i));
            improved |= TryWindow(order, i, window, cost);
          }
          if (Exhausted()) return cost;
        }
        // swap two stops.
        for (size_t i = 0; i + 1 < n; ++i) {
          for (size_t j = i + 1; j < n; ++j) {
            window.assign(order.begin() + static_cast<long>(i),
                          order.begin() + static_cast<long>(j + 1));
            std::swap(window.front(), window.back());
            improved |= TryWindow(order, i, window, cost);
          }
          if (Exhausted()) return cost;
        }
      }
      return cost;
    }

    // A double bridge (for 8+ stops) or a random segment reversal.
    void Perturb(std::vector<int>& order) {
      const int n = static_cast<int>(order.size());
      if (n >= 8) {
        std::vector<int> cuts(3);
        std::uniform_int_distribution<int> pick(1, n - 1);
        for (int& cut : cuts) cut = pick(rng_);
        std::sort(cuts.begin(), cuts.end());
        if (cuts[0] != cuts[1] && cuts[1] != cuts[2]) {
          std::vector<int> result(order.begin(), order.begin() + cuts[0]);
          result.insert(result.end(), order.begin() + cuts[2], order.end());
          result.insert(result.end(), order.begin() + cuts[1], order.begin() + cuts[2]);
          result.insert(result.end(), order.begin() + cuts[0], order.begin() + cuts[1]);
          order.swap(result);
          return;
        }
      }
      std::uniform_int_distribution<int> pick(0, n - 1);
      int i = pick(rng_);
      int j = pick(rng_);
      if (i > j) std::swap(i, j);
      if (i == j) {  // widen to a segment of at least two stops
        j = std::min(n - 1, i + 1);
        i = std::max(0, j - 1);
      }
      std::reverse(order.begin() + i, order.begin() + j + 1);
    }

    const Instance& instance_;
    const RouteObjective& objective_;
    const SolverOptions& options_;
    std::chrono::steady_clock::time_point deadline_;
    double work_budget_;
    bool stop_at_deadline_;
    double work_ = 0;
    std::mt19937_64 rng_;
    int clock_checks_ = 0;
    std::vector<double> prefix_cost_;
    std::vector<double> mass_before_;
  };
};

// Exact when it fits the limits, otherwise heuristic.
class AutoSolver final : public Solver {
 public:
  absl::string_view name() const override { return "auto"; }
  absl::StatusOr<Solution> Solve(const Instance& instance, const RouteObjective& objective,
                                 const SolverOptions& options) const override {
    if (instance.n <= options.exact_max_stops && instance.n <= 30 &&
        ExactSolverBytes(instance.n) <= options.exact_max_memory_bytes) {
      return ExactSolver().Solve(instance, objective, options);
    }
    return HeuristicSolver().Solve(instance, objective, options);
  }
};

// Refuses an instance whose route costs could overflow (a leg beyond kMaxLeg, in metres or, for
// expected_time, seconds: coordinates or lengths out of any farm's range, or a walking speed near
// zero), so that no solver compares infinities and finds no order.
class FiniteCostSolver final : public Solver {
 public:
  explicit FiniteCostSolver(std::unique_ptr<Solver> solver) : solver_(std::move(solver)) {}
  absl::string_view name() const override { return solver_->name(); }
  absl::StatusOr<Solution> Solve(const Instance& instance, const RouteObjective& objective,
                                 const SolverOptions& options) const override {
    // n² legs of this length, weighted by eq. 3's λ (at most 1e6), stay far from overflow.
    constexpr double kMaxLeg = 1e12;
    auto too_long = [](double leg) { return !(leg >= 0 && leg <= kMaxLeg); };
    const auto start = std::find_if(instance.start_distance.begin(),
                                    instance.start_distance.end(), too_long);
    const auto between = std::find_if(instance.dist.begin(), instance.dist.end(), too_long);
    if (start != instance.start_distance.end() || between != instance.dist.end()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "a leg of the route costs ",
          start != instance.start_distance.end() ? *start : *between,
          " (limit ", kMaxLeg,
          "): waypoint coordinates, edge lengths or the walking speed are out of range"));
    }
    return solver_->Solve(instance, objective, options);
  }

 private:
  std::unique_ptr<Solver> solver_;
};

}  // namespace

absl::Status SolverOptions::Validate() const {
  if (permutation_max_stops < 0 || permutation_max_stops > 12) {
    return absl::InvalidArgumentError("permutation_max_stops must be within 0..12");
  }
  if (exact_max_stops < 0 || exact_max_stops > 30) {
    return absl::InvalidArgumentError("exact_max_stops must be within 0..30");
  }
  if (time_budget_ms < 1 || time_budget_ms > 60000) {
    return absl::InvalidArgumentError(
        absl::StrCat("time_budget_ms ", time_budget_ms, " must be within 1..60000"));
  }
  if (heuristic_patience < 0) return absl::InvalidArgumentError("heuristic_patience must be >= 0");
  return absl::OkStatus();
}

size_t ExactSolverBytes(int n) {
  if (n <= 0) return 0;
  if (n >= 40) return std::numeric_limits<size_t>::max();
  const size_t cells = (size_t{1} << n) * static_cast<size_t>(n);
  return cells * (sizeof(double) + sizeof(int8_t)) + (size_t{1} << n) * sizeof(double);
}

namespace {

struct SolverEntry {
  const char* name;
  std::unique_ptr<Solver> (*make)();
};

template <typename T>
std::unique_ptr<Solver> Make() {
  return std::make_unique<T>();
}

constexpr SolverEntry kSolvers[] = {
    {"auto", &Make<AutoSolver>},
    {"exact", &Make<ExactSolver>},
    {"heuristic", &Make<HeuristicSolver>},
    {"permutation", &Make<PermutationSolver>},
};

}  // namespace

std::vector<std::string> SolverNames() {
  std::vector<std::string> names;
  for (const SolverEntry& entry : kSolvers) names.emplace_back(entry.name);
  return names;
}

absl::StatusOr<std::unique_ptr<Solver>> MakeSolver(absl::string_view name) {
  if (name.empty()) name = "auto";
  for (const SolverEntry& entry : kSolvers) {
    if (name == entry.name) return std::make_unique<FiniteCostSolver>(entry.make());
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown solver \"", name, "\" (expected one of ",
                                                 absl::StrJoin(SolverNames(), ", "), ")"));
}

}  // namespace losae::planning
