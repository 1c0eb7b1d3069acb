#include "services/reasoning/tools/dev_set.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "nlohmann/json.hpp"

namespace losae::reasoning {

absl::StatusOr<std::vector<DevFarm>> LoadDevSet(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read the development set ", path));
  std::vector<DevFarm> farms;
  try {
    const nlohmann::json dev = nlohmann::json::parse(in);
    for (const nlohmann::json& f : dev.at("farms")) {
      DevFarm farm;
      farm.name = f.at("name").get<std::string>();
      std::set<std::string> labels;
      for (const auto& [place, members] : f.at("places").items()) {
        farm.places.push_back(members.get<std::vector<std::string>>());
        labels.insert(farm.places.back().begin(), farm.places.back().end());
      }
      farm.labels.assign(labels.begin(), labels.end());
      for (const nlohmann::json& item : f.at("items")) {
        DevItem dev_item{item.at("target").get<std::string>(),
                         item.at("near").get<std::vector<std::string>>()};
        for (const std::string& near : dev_item.near) {
          if (labels.count(near) == 0) {
            return absl::InvalidArgumentError(
                absl::StrCat(path, ": ", farm.name, ": \"", near, "\" is in no place"));
          }
        }
        farm.items.push_back(std::move(dev_item));
      }
      farms.push_back(std::move(farm));
    }
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", e.what()));
  }
  return farms;
}

int BestRank(const std::vector<std::string>& labels, const std::vector<double>& probability,
             const std::vector<std::string>& near) {
  int best = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (std::find(near.begin(), near.end(), labels[i]) == near.end()) continue;
    int rank = 1;
    for (size_t j = 0; j < labels.size(); ++j) rank += j != i && probability[j] >= probability[i];
    if (best == 0 || rank < best) best = rank;
  }
  return best;
}

absl::StatusOr<RankFigures> EvaluateDevSet(Scorer& scorer, const std::vector<DevFarm>& farms) {
  RankFigures figures;
  double log_sum = 0;
  size_t labels = 0;
  for (const DevFarm& farm : farms) {
    for (const DevItem& item : farm.items) {
      absl::StatusOr<ScoreResult> result = scorer.ScoreObjectsInPlaces(
          item.target, farm.labels, farm.places, absl::InfiniteFuture());
      if (!result.ok()) return result.status();
      std::vector<double> p;
      double p_near = 0;
      for (const LabelScore& s : result->scores) {
        p.push_back(s.probability);
        if (std::find(item.near.begin(), item.near.end(), s.label) != item.near.end()) {
          p_near += s.probability;
        }
      }
      const int rank = BestRank(farm.labels, p, item.near);
      ++figures.count;
      labels += farm.labels.size();
      figures.top1 += rank == 1;
      figures.top3 += rank >= 1 && rank <= 3;
      log_sum += std::log(std::max(p_near, 1e-300));
    }
  }
  if (figures.count > 0) {
    figures.mean_log_probability = log_sum / figures.count;
    figures.mean_labels = static_cast<int>(labels / static_cast<size_t>(figures.count));
  }
  return figures;
}

}  // namespace losae::reasoning
