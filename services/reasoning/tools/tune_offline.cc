// losae-tune-offline [--dev FILE] [--embeddings FILE] [--wordnet DIR]
//
// Chooses the offline scorer's weights on the development set, and only there: a grid over the
// weights of each kind of evidence (the embedding's weight fixed as the unit of scale), scored by
// top-1 + top-3 hits (mean reciprocal rank breaking ties). It also prints a leave-one-farm-out
// estimate (the weights chosen on five farms, scored on the sixth) of how the choice carries to
// unseen farms, and calibrates on those held-out farms: of the temperatures and uniform mixes whose
// searches find the target in 99 % of held-out items, the one whose searches take the least time.
// The searches are the product's default (losae-eval's offline episode: the search policy and the
// planner in process) on layouts of the development farms (dev_layouts.h), with a detector that
// never misses, so that a failure is reasoning's: its probabilities left the target's stop outside
// the mass a search covers before it gives up.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "common/config/flags.h"
#include "common/search/offline_episode.h"
#include "services/reasoning/core/offline_scorer.h"
#include "services/reasoning/tools/dev_layouts.h"
#include "services/reasoning/tools/dev_set.h"
#include "services/planning/core/planner.h"
#include "services/planning/core/stop_planner.h"

namespace losae::reasoning {
namespace {

// The mass a search covers before it gives up (FindObjectRequest.stop_mass's default).
constexpr double kStopMass = 0.95;
// How often the held-out searches must find the target. The product's target is SR >= 0.95 with
// perception misses and drift taking their share: reasoning may cost at most 1 %.
constexpr double kCoverage = 0.99;
// Layouts per development farm: each item is searched for on every one.
constexpr int kLayouts = 6;

// One farm's parts, computed once.
struct FarmParts {
  std::vector<std::string> labels;
  std::vector<std::vector<RelatednessParts>> between;
  std::vector<std::vector<int>> places;
  std::vector<std::vector<RelatednessParts>> to_target;  // per item
  std::vector<std::vector<std::string>> near;            // per item
};

FarmParts Precompute(const OfflineScorer& scorer, const DevFarm& farm) {
  FarmParts parts;
  parts.labels = farm.labels;
  const size_t n = farm.labels.size();
  parts.between.assign(n, std::vector<RelatednessParts>(n));
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      parts.between[i][j] = parts.between[j][i] = scorer.Parts(farm.labels[i], farm.labels[j]);
    }
  }
  for (const std::vector<std::string>& place : farm.places) {
    std::vector<int> group;
    for (const std::string& label : place) {
      group.push_back(static_cast<int>(
          std::lower_bound(farm.labels.begin(), farm.labels.end(), label) - farm.labels.begin()));
    }
    if (group.size() > 1) parts.places.push_back(group);
  }
  for (const DevItem& item : farm.items) {
    std::vector<RelatednessParts> row;
    for (const std::string& label : farm.labels) row.push_back(scorer.Parts(item.target, label));
    parts.to_target.push_back(std::move(row));
    parts.near.push_back(item.near);
  }
  return parts;
}

// p(near | target) over the labels, as OfflineScorer gives it: the softmax of the scores (already
// divided by the temperature), mixed with the uniform distribution.
std::vector<double> Probabilities(const std::vector<double>& scores, double uniform_mix) {
  const double top = *std::max_element(scores.begin(), scores.end());
  double z = 0;
  for (double x : scores) z += std::exp(x - top);
  std::vector<double> p;
  for (double x : scores) {
    p.push_back((1 - uniform_mix) * std::exp(x - top) / z +
                uniform_mix / static_cast<double>(scores.size()));
  }
  return p;
}

struct SearchTally {
  int episodes = 0, found = 0;
  double seconds = 0, pe = 0;
};

// The default search for every item of `farm` on each of its layouts, with `config`'s
// probabilities.
absl::Status Search(const FarmParts& farm, const std::vector<std::string>& targets,
                    const std::vector<world::World>& layouts, const OfflineScorerConfig& config,
                    SearchTally& tally) {
  // The product's default search, as the evaluator's `default` runs it.
  const search::MethodTraits method{planning::kDefaultObjective};
  planning::InProcessPlannerFactory planners;
  std::map<std::string, double> answer;
  search::Reasoner reasoner;
  reasoner.score_objects = [&](const std::string&, const std::vector<std::string>&,
                               const std::vector<std::vector<std::string>>&) {
    return absl::StatusOr<std::map<std::string, double>>(answer);
  };
  std::vector<std::map<std::string, double>> answers;
  for (size_t item = 0; item < farm.to_target.size(); ++item) {
    const std::vector<double> p = Probabilities(
        CombinedScores(farm.to_target[item], farm.between, farm.places, config), config.uniform_mix);
    std::map<std::string, double> by_label;
    for (size_t i = 0; i < p.size(); ++i) by_label[farm.labels[i]] = p[i];
    answers.push_back(std::move(by_label));
  }
  for (const world::World& layout : layouts) {
    for (size_t trial = 0; trial < layout.trials.size(); ++trial) {
      const size_t item = static_cast<size_t>(
          std::find(targets.begin(), targets.end(), layout.trials[trial].target) - targets.begin());
      answer = answers[item];
      absl::StatusOr<search::OfflineEpisode> episode =
          search::RunOfflineEpisode(layout, static_cast<int>(trial), "start", method, "default",
                                    reasoner, search::OfflineOptions{}, planners);
      if (!episode.ok()) return episode.status();
      ++tally.episodes;
      tally.found += episode->found;
      tally.seconds += episode->seconds;
      tally.pe += episode->pe;
    }
  }
  return absl::OkStatus();
}

struct Tally {
  int top1 = 0, top3 = 0, count = 0;
  double reciprocal = 0, log_p = 0;
  int covered = 0;  // items whose near label is inside the 95 % mass a search covers first
  double objective() const { return top1 + top3 + 1e-3 * reciprocal; }
};

void Score(const FarmParts& farm, const OfflineScorerConfig& config, Tally& tally) {
  for (size_t item = 0; item < farm.to_target.size(); ++item) {
    std::vector<double> s = CombinedScores(farm.to_target[item], farm.between, farm.places, config);
    const int rank = BestRank(farm.labels, s, farm.near[item]);
    ++tally.count;
    tally.top1 += rank == 1;
    tally.top3 += rank >= 1 && rank <= 3;
    tally.reciprocal += rank >= 1 ? 1.0 / rank : 0;
    const double top = *std::max_element(s.begin(), s.end());
    double z = 0, near = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      const double e = std::exp(s[i] - top);
      z += e;
      if (std::find(farm.near[item].begin(), farm.near[item].end(), farm.labels[i]) !=
          farm.near[item].end()) {
        near += e;
      }
    }
    const double n = static_cast<double>(s.size());
    const double hits = static_cast<double>(
        std::count_if(farm.labels.begin(), farm.labels.end(), [&](const std::string& l) {
          return std::find(farm.near[item].begin(), farm.near[item].end(), l) !=
                 farm.near[item].end();
        }));
    tally.log_p += std::log((1 - config.uniform_mix) * near / z + config.uniform_mix * hits / n);
    std::vector<std::pair<double, size_t>> ranked;
    const std::vector<double> p = Probabilities(s, config.uniform_mix);
    for (size_t i = 0; i < p.size(); ++i) ranked.push_back({p[i], i});
    std::sort(ranked.rbegin(), ranked.rend());
    double mass = 0;
    for (const auto& [p, i] : ranked) {
      if (std::find(farm.near[item].begin(), farm.near[item].end(), farm.labels[i]) !=
          farm.near[item].end()) {
        ++tally.covered;
        break;
      }
      mass += p;
      if (mass >= kStopMass) break;
    }
  }
}

std::vector<OfflineScorerConfig> Grid() {
  std::vector<OfflineScorerConfig> grid;
  OfflineScorerConfig c;
  for (double taxonomy : {0.0, 0.15, 0.3, 0.5})
    for (double gloss : {0.0, 0.15, 0.3})
      for (double lexical : {0.0, 0.3, 0.6, 0.9, 1.2})
       for (double same_head : {0.0, 0.4, 0.8, 1.2})
        for (double definition : {0.0, 0.3, 0.6, 0.9})
          for (double part : {0.0, 0.2, 0.4})
            for (double domain : {0.0, 0.3})
              for (double place : {0.0, 0.25, 0.5, 1.0})
                for (double hubness : {0.0, 0.25, 0.5, 0.75}) {
                  c.domain_weight = domain;
                  c.taxonomy_weight = taxonomy;
                  c.gloss_weight = gloss;
                  c.lexical_weight = lexical;
                  c.same_head_weight = same_head;
                  c.definition_weight = definition;
                  c.part_weight = part;
                  c.place_weight = place;
                  c.hubness_weight = hubness;
                  grid.push_back(c);
                }
  return grid;
}

Tally ScoreAll(const std::vector<FarmParts>& farms, const OfflineScorerConfig& config,
               int skip = -1) {
  Tally tally;
  for (size_t f = 0; f < farms.size(); ++f) {
    if (static_cast<int>(f) != skip) Score(farms[f], config, tally);
  }
  return tally;
}

size_t Best(const std::vector<FarmParts>& farms, const std::vector<OfflineScorerConfig>& grid,
            int skip) {
  size_t best = 0;
  double best_objective = -1;
  for (size_t g = 0; g < grid.size(); ++g) {
    const double objective = ScoreAll(farms, grid[g], skip).objective();
    if (objective > best_objective) {
      best_objective = objective;
      best = g;
    }
  }
  return best;
}

std::string Describe(const OfflineScorerConfig& c) {
  return absl::StrFormat(
      "embedding %.2f taxonomy %.2f gloss %.2f lexical %.2f same head %.2f definition %.2f part %.2f "
      "domain %.2f place %.2f hubness %.2f",
      c.embedding_weight, c.taxonomy_weight, c.gloss_weight, c.lexical_weight, c.same_head_weight,
      c.definition_weight,
      c.part_weight, c.domain_weight, c.place_weight, c.hubness_weight);
}

int Run(int argc, char** argv) {
  std::string dev_path =
      std::string(LOSAE_SOURCE_DIR) + "/services/reasoning/testing/dev_pairs.json";
  std::string embeddings = DefaultEmbeddingsPath(), wordnet = "/usr/share/wordnet";
  config::FlagSet flags("losae-tune-offline",
                        "chooses the offline scorer's weights on the development set");
  flags.AddString("dev", &dev_path, "the development set");
  flags.AddString("embeddings", &embeddings, "GloVe vectors (.vec)");
  flags.AddString("wordnet", &wordnet, "WordNet 3.0 dictionary directory");
  absl::StatusOr<std::vector<std::string>> positional = flags.Parse(argc, argv);
  if (flags.help_requested()) {
    std::puts(flags.Help().c_str());
    return 0;
  }
  if (!positional.ok() || !positional->empty()) {
    std::fprintf(stderr, "losae-tune-offline: %s\n",
                 positional.ok() ? "no positional arguments"
                                 : std::string(positional.status().message()).c_str());
    return 2;
  }
  absl::StatusOr<std::vector<DevFarm>> dev = LoadDevSet(dev_path);
  if (!dev.ok()) {
    std::fprintf(stderr, "losae-tune-offline: %s\n", std::string(dev.status().message()).c_str());
    return 1;
  }
  auto scorer = OfflineScorer::Load(embeddings, wordnet);
  if (!scorer.ok()) {
    std::fprintf(stderr, "losae-tune-offline: %s\n",
                 std::string(scorer.status().message()).c_str());
    return 1;
  }
  std::vector<FarmParts> farms;
  for (const DevFarm& farm : *dev) farms.push_back(Precompute(**scorer, farm));
  const std::vector<OfflineScorerConfig> grid = Grid();
  std::printf("%zu farms, %d pairs, %zu configurations\n", farms.size(),
              ScoreAll(farms, OfflineScorerConfig{}).count, grid.size());

  const Tally defaults = ScoreAll(farms, OfflineScorerConfig{});
  std::printf("current defaults: top-1 %d/%d, top-3 %d/%d\n", defaults.top1, defaults.count,
              defaults.top3, defaults.count);

  // Leave one farm out: weights chosen on the other five; the figures, and the calibration, on
  // the sixth. Temperature and the uniform mix are chosen by the searches they lead to on the
  // held-out farm's layouts: the probabilities must be no more confident than the scorer is right
  // on farms it was not fitted to (a search gives up once it has covered most of the mass).
  const std::vector<double> temperatures = {0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7};
  const std::vector<double> mixes = {0.0, 0.05, 0.1, 0.2, 0.3};
  std::vector<std::vector<Tally>> calibration(temperatures.size(),
                                              std::vector<Tally>(mixes.size()));
  std::vector<std::vector<SearchTally>> searches(temperatures.size(),
                                                 std::vector<SearchTally>(mixes.size()));
  Tally held_out;
  for (size_t f = 0; f < farms.size(); ++f) {
    const size_t best = Best(farms, grid, static_cast<int>(f));
    Tally one;
    Score(farms[f], grid[best], one);
    std::printf("leave out %-28s top-1 %2d/%2d top-3 %2d/%2d  (%s)\n", (*dev)[f].name.c_str(),
                one.top1, one.count, one.top3, one.count, Describe(grid[best]).c_str());
    held_out.top1 += one.top1;
    held_out.top3 += one.top3;
    held_out.count += one.count;
    std::vector<world::World> layouts;
    for (int k = 0; k < kLayouts; ++k)
      layouts.push_back(LayOutDevFarm((*dev)[f], 1000 * (f + 1) + static_cast<uint64_t>(k)));
    std::vector<std::string> targets;
    for (const DevItem& item : (*dev)[f].items) targets.push_back(item.target);
    for (size_t t = 0; t < temperatures.size(); ++t) {
      for (size_t m = 0; m < mixes.size(); ++m) {
        OfflineScorerConfig calibrated = grid[best];
        calibrated.temperature = temperatures[t];
        calibrated.uniform_mix = mixes[m];
        Score(farms[f], calibrated, calibration[t][m]);
        if (absl::Status s = Search(farms[f], targets, layouts, calibrated, searches[t][m]);
            !s.ok()) {
          std::fprintf(stderr, "losae-tune-offline: %s: %s\n", (*dev)[f].name.c_str(),
                       std::string(s.message()).c_str());
          return 1;
        }
      }
    }
  }
  std::printf("leave-one-farm-out: top-1 %.2f, top-3 %.2f\n",
              static_cast<double>(held_out.top1) / held_out.count,
              static_cast<double>(held_out.top3) / held_out.count);
  // The calibration a search needs: its held-out searches find the target in at least 99 % of
  // episodes; among those, the least mean time (what the default search minimises). Label
  // coverage (the near label inside the 95 % of mass sorted by probability) is printed beside it:
  // it is what the tuner used to ask, and it overstates what a search covers.
  size_t best_t = 0, best_m = 0;
  bool found = false;
  for (size_t t = 0; t < temperatures.size(); ++t) {
    for (size_t m = 0; m < mixes.size(); ++m) {
      const Tally& c = calibration[t][m];
      const SearchTally& s = searches[t][m];
      std::printf(
          "  temperature %.2f mix %.2f: held-out searches found %.3f, mean time %.1f s, PE %.3f;"
          " label coverage %.3f, mean log p %.3f\n",
          temperatures[t], mixes[m], static_cast<double>(s.found) / s.episodes,
          s.seconds / s.episodes, s.pe / s.episodes, static_cast<double>(c.covered) / c.count,
          c.log_p / c.count);
      const SearchTally& b = searches[best_t][best_m];
      if (s.found < kCoverage * s.episodes) {
        // None good enough yet: keep the one that finds most.
        if (!found && s.found > b.found) best_t = t, best_m = m;
        continue;
      }
      if (!found || s.seconds < b.seconds) best_t = t, best_m = m;
      found = true;
    }
  }
  OfflineScorerConfig chosen = grid[Best(farms, grid, -1)];
  chosen.temperature = temperatures[best_t];
  chosen.uniform_mix = mixes[best_m];
  const Tally all = ScoreAll(farms, chosen);
  std::printf("chosen on all farms: %s; calibrated held out: temperature %.2f uniform mix %.2f\n",
              Describe(chosen).c_str(), chosen.temperature, chosen.uniform_mix);
  std::printf("  top-1 %d/%d, top-3 %d/%d, mean log p(near) %.3f (held out %.3f)\n", all.top1,
              all.count, all.top3, all.count, all.log_p / all.count,
              calibration[best_t][best_m].log_p / held_out.count);
  if (!found) {
    std::printf("  no calibration finds the target in %.0f %% of held-out searches\n",
                kCoverage * 100);
  }
  return 0;
}

}  // namespace
}  // namespace losae::reasoning

int main(int argc, char** argv) { return losae::reasoning::Run(argc, argv); }
