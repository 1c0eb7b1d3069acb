// Planning benchmark (tools/bench.sh planning): Google Benchmark timings of the solvers on random
// farm-like instances with fixed seeds, then a summary of the targets: exact vs permutation
// speed-up and cost agreement, exact at 16 and 20 stops (time, memory), heuristic quality.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "common/world/world.h"
#include "services/planning/core/solver.h"
#include "services/planning/testing/random_farm.h"
#include "tools/eval/evaluation.h"

namespace losae::planning {
namespace {

constexpr uint64_t kSeed = 20261213;

const Instance& InstanceWithStops(int stops) {
  static auto* cache = new std::map<int, Instance>();
  auto it = cache->find(stops);
  if (it != cache->end()) return it->second;
  std::mt19937_64 rng(kSeed + static_cast<uint64_t>(stops));
  Instance instance = testing::MakeRandomFarm(rng, std::max(2 * stops, stops + 10), stops).instance;
  return cache->emplace(stops, std::move(instance)).first->second;
}

SolverOptions Options() {
  SolverOptions options;
  options.time_budget_ms = 150;
  return options;
}

void Solve(benchmark::State& state, const char* solver_name, const RouteObjective& objective) {
  const Instance& instance = InstanceWithStops(static_cast<int>(state.range(0)));
  std::unique_ptr<Solver> solver = *MakeSolver(solver_name);
  const SolverOptions options = Options();
  for (auto _ : state) {
    absl::StatusOr<Solution> solution = solver->Solve(instance, objective, options);
    if (!solution.ok()) {
      state.SkipWithError(std::string(solution.status().message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(solution->cost);
  }
}

const LosaeObjective kLosae(1.0);
const ExpectedDistanceObjective kExpected;

void BM_Permutation(benchmark::State& state) { Solve(state, "permutation", kLosae); }
void BM_Exact(benchmark::State& state) { Solve(state, "exact", kLosae); }
void BM_ExactExpectedDistance(benchmark::State& state) { Solve(state, "exact", kExpected); }
void BM_Heuristic(benchmark::State& state) { Solve(state, "heuristic", kLosae); }

BENCHMARK(BM_Permutation)->DenseRange(8, 10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Exact)->DenseRange(8, 10)->Arg(12)->Arg(16)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExactExpectedDistance)->Arg(16)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Heuristic)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(500)
    ->Unit(benchmark::kMillisecond);

// Median wall time of `repeat` runs.
template <typename F>
double MedianSeconds(int repeat, F run) {
  std::vector<double> times;
  for (int i = 0; i < repeat; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run();
    times.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

double SolveCost(const char* solver, const Instance& instance, const RouteObjective& objective,
                 const SolverOptions& options = Options()) {
  return (*MakeSolver(solver))->Solve(instance, objective, options)->cost;
}

void PrintSummary() {
  std::printf("\n== Targets (issue: planning service)\n");
  std::printf("exact vs permutation (losae objective, same instance):\n");
  for (int n = 8; n <= 10; ++n) {
    const Instance& instance = InstanceWithStops(n);
    const double permutation =
        MedianSeconds(3, [&] { SolveCost("permutation", instance, kLosae); });
    const double exact = MedianSeconds(101, [&] { SolveCost("exact", instance, kLosae); });
    const double difference =
        std::abs(SolveCost("permutation", instance, kLosae) - SolveCost("exact", instance, kLosae));
    std::printf(
        "  n=%2d  permutation %9.3f ms  exact %8.4f ms  speed-up %8.0fx  |cost diff| %.1e\n", n,
        permutation * 1e3, exact * 1e3, permutation / exact, difference);
  }
  for (int n : {12, 16, 20}) {
    const Instance& instance = InstanceWithStops(n);
    const double exact =
        MedianSeconds(n == 20 ? 3 : 11, [&] { SolveCost("exact", instance, kLosae); });
    std::printf("  exact n=%2d  %9.2f ms  table %6.1f MiB\n", n, exact * 1e3,
                static_cast<double>(ExactSolverBytes(n)) / (1 << 20));
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("  peak resident memory of this process so far: %.1f MiB\n",
              static_cast<double>(usage.ru_maxrss) / 1024);

  std::printf("heuristic quality:\n");
  for (const RouteObjective* objective : {static_cast<const RouteObjective*>(&kLosae),
                                          static_cast<const RouteObjective*>(&kExpected)}) {
    std::mt19937_64 rng(kSeed);
    int within = 0;
    double worst = 0;
    const int trials = 100;
    for (int t = 0; t < trials; ++t) {
      const Instance instance = testing::MakeRandomFarm(rng, 30, 14).instance;
      const double exact = SolveCost("exact", instance, *objective);
      const double heuristic = SolveCost("heuristic", instance, *objective);
      // Gap relative to the optimum's magnitude (eq. 3 costs can be near zero or negative).
      const double gap = (heuristic - exact) / std::max(1e-9, std::abs(exact));
      worst = std::max(worst, gap);
      if (gap <= 0.01 + 1e-12) ++within;
    }
    std::printf("  %-17s n=14: within 1%% of exact on %d/%d instances (worst gap %.3f%%)\n",
                std::string(objective->name()).c_str(), within, trials, worst * 100);
  }
  const Instance& twenty = InstanceWithStops(20);
  const double exact20 = SolveCost("exact", twenty, kLosae);
  const double heuristic20 = SolveCost("heuristic", twenty, kLosae);
  std::printf("  losae n=20: heuristic %.4f vs exact %.4f (gap %.3f%%)\n", heuristic20, exact20,
              100 * (heuristic20 - exact20) / std::abs(exact20));
  for (int n : {200, 500}) {
    const Instance& instance = InstanceWithStops(n);
    const double seconds = MedianSeconds(5, [&] { SolveCost("heuristic", instance, kLosae); });
    std::printf("  heuristic n=%d: %.1f ms (budget %d ms)\n", n, seconds * 1e3,
                Options().time_budget_ms);
  }
}

// Does an objective follow its probabilities? Reasoning is replaced by a distribution of known
// quality: the label of the object each target really sits next to gets a share q of the mass, the
// other labels share the rest evenly. Every trial of the generated farms (tools/worlds/generated,
// shapes unlike the hand-designed farms) from 5 starts, walked by the offline evaluator (the
// orchestrator's search policy).
void PrintProbabilitySweep() {
  std::vector<std::string> paths;
  for (const auto& entry :
       std::filesystem::directory_iterator(LOSAE_SOURCE_DIR "/tools/worlds/generated")) {
    if (entry.path().extension() == ".json") paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  std::vector<world::World> worlds;
  for (const std::string& path : paths) {
    absl::StatusOr<world::World> w = world::LoadWorldFile(path);
    if (w.ok()) worlds.push_back(*std::move(w));
  }
  std::printf(
      "\n== PE against probability quality (q-sweep): %zu generated farms, 5 starts per "
      "trial\n",
      worlds.size());
  absl::StatusOr<std::vector<eval::Method>> methods = eval::ParseMethods(
      "default,losae,expected_distance,hottest_object,hottest_waypoint,room_search,uniform");
  const std::vector<double> qs = {0.1, 0.3, 0.6, 0.9};
  std::printf("  %-18s", "objective");
  for (double q : qs) std::printf("  q=%.1f", q);
  std::printf("\n");
  for (const eval::Method& method : *methods) {
    if (method.objective == "room_search") continue;  // the generated farms have no rooms
    std::printf("  %-18s", method.name().c_str());
    for (double q : qs) {
      double pe = 0;
      int episodes = 0;
      for (const world::World& w : worlds) {
        for (int t = 0; t < static_cast<int>(w.trials.size()); ++t) {
          const world::Trial& trial = w.trials[static_cast<size_t>(t)];
          const world::Object* nearest = nullptr;
          double best = 1e18;
          for (const world::Object& o : w.objects) {
            const double d = std::hypot(o.x - trial.target_xyz[0], o.y - trial.target_xyz[1]);
            if (d < best) best = d, nearest = &o;
          }
          eval::Reasoner reasoner;
          reasoner.score_objects = [&](const std::string&, const std::vector<std::string>& labels,
                                       const std::vector<std::vector<std::string>>&)
              -> absl::StatusOr<std::map<std::string, double>> {
            std::map<std::string, double> p;
            for (const std::string& l : labels)
              p[l] = l == nearest->label ? q : (1 - q) / static_cast<double>(labels.size() - 1);
            return p;
          };
          for (const std::string& start : eval::TrialStarts(w, t, 5, 1)) {
            absl::StatusOr<eval::EpisodeResult> e =
                eval::RunOfflineEpisode(w, t, start, method, reasoner, eval::OfflineOptions{});
            if (!e.ok()) continue;
            pe += e->pe;
            ++episodes;
          }
        }
      }
      std::printf("  %5.3f", episodes > 0 ? pe / episodes : 0.0);
    }
    std::printf("\n");
  }
  std::printf(
      "  (target: default at q=0.6 >= 0.93; an objective that uses probabilities rises "
      "with q)\n");
}

}  // namespace
}  // namespace losae::planning

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  losae::planning::PrintSummary();
  losae::planning::PrintProbabilitySweep();
  return 0;
}
