// The offline scorer's development set (services/reasoning/testing/dev_pairs.json): farms laid
// out as places, and targets with the labels a worker would look near first. Scorer settings are
// chosen on it; the worlds' trials stay held out.
#ifndef LOSAE_SERVICES_REASONING_TOOLS_DEV_SET_H_
#define LOSAE_SERVICES_REASONING_TOOLS_DEV_SET_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/reasoning/core/scorer.h"

namespace losae::reasoning {

struct DevItem {
  std::string target;
  std::vector<std::string> near;
};

struct DevFarm {
  std::string name;
  std::vector<std::string> labels;               // distinct, sorted
  std::vector<std::vector<std::string>> places;  // labels remembered together
  std::vector<DevItem> items;
};

absl::StatusOr<std::vector<DevFarm>> LoadDevSet(const std::string& path);

// Ranks 1-based: the best rank of any `near` label when `probability` (aligned with `labels`) is
// sorted descending; ties count against it. 0 when no near label is among the labels.
int BestRank(const std::vector<std::string>& labels, const std::vector<double>& probability,
             const std::vector<std::string>& near);

struct RankFigures {
  int top1 = 0;
  int top3 = 0;
  int count = 0;
  // Mean of log p(near): the summed probability of the item's near labels.
  double mean_log_probability = 0;
  int mean_labels = 0;  // seen labels per query
};

// Scores every item of every farm with `scorer`, giving it the farm's places.
absl::StatusOr<RankFigures> EvaluateDevSet(Scorer& scorer, const std::vector<DevFarm>& farms);

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_TOOLS_DEV_SET_H_
