// losae-tune-offline [--dev FILE] [--embeddings FILE] [--wordnet DIR]
//
// Chooses the offline scorer's weights on the development set, and only there: a grid over the
// weights of each kind of evidence (the embedding's weight fixed as the unit of scale), scored by
// top-1 + top-3 hits (mean reciprocal rank breaking ties); then the temperature that maximises
// the mean log-probability of the near labels. It also prints a leave-one-farm-out estimate (the
// weights chosen on five farms, scored on the sixth) of how the choice carries to unseen farms.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "common/config/flags.h"
#include "services/reasoning/core/offline_scorer.h"
#include "services/reasoning/tools/dev_set.h"

namespace losae::reasoning {
namespace {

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

struct Tally {
  int top1 = 0, top3 = 0, count = 0;
  double reciprocal = 0, log_p = 0;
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
    tally.log_p += std::log(near / z);
  }
}

std::vector<OfflineScorerConfig> Grid() {
  std::vector<OfflineScorerConfig> grid;
  OfflineScorerConfig c;
  for (double taxonomy : {0.0, 0.15, 0.3, 0.5})
    for (double gloss : {0.0, 0.15, 0.3})
      for (double lexical : {0.0, 0.3, 0.6, 0.9, 1.2})
        for (double definition : {0.0, 0.3, 0.6, 0.9})
          for (double part : {0.0, 0.2, 0.4})
            for (double place : {0.0, 0.25, 0.5, 1.0})
              for (double hubness : {0.0, 0.25, 0.5, 0.75}) {
                c.taxonomy_weight = taxonomy;
                c.gloss_weight = gloss;
                c.lexical_weight = lexical;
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
      "embedding %.2f taxonomy %.2f gloss %.2f lexical %.2f definition %.2f part %.2f place %.2f "
      "hubness %.2f",
      c.embedding_weight, c.taxonomy_weight, c.gloss_weight, c.lexical_weight, c.definition_weight,
      c.part_weight, c.place_weight, c.hubness_weight);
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
  }
  std::printf("leave-one-farm-out: top-1 %.2f, top-3 %.2f\n",
              static_cast<double>(held_out.top1) / held_out.count,
              static_cast<double>(held_out.top3) / held_out.count);

  OfflineScorerConfig chosen = grid[Best(farms, grid, -1)];
  double best_log_p = -1e300;
  double best_temperature = chosen.temperature;
  for (double t : {0.02, 0.03, 0.05, 0.07, 0.1, 0.15, 0.2, 0.3}) {
    chosen.temperature = t;
    const Tally tally = ScoreAll(farms, chosen);
    if (tally.log_p > best_log_p) {
      best_log_p = tally.log_p;
      best_temperature = t;
    }
  }
  chosen.temperature = best_temperature;
  const Tally all = ScoreAll(farms, chosen);
  std::printf("chosen on all farms: %s temperature %.2f\n", Describe(chosen).c_str(),
              chosen.temperature);
  std::printf("  top-1 %d/%d, top-3 %d/%d, mean log p(near) %.3f\n", all.top1, all.count, all.top3,
              all.count, all.log_p / all.count);
  return 0;
}

}  // namespace
}  // namespace losae::reasoning

int main(int argc, char** argv) { return losae::reasoning::Run(argc, argv); }
