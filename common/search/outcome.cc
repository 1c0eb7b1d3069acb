#include "common/search/outcome.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace losae::search {

const char* UnsearchedReason(Unsearched why) {
  switch (why) {
    case Unsearched::kNotReached: return "navigation failed";
    case Unsearched::kNoImage: return "camera unavailable";
    case Unsearched::kNotRead: return "perception unavailable";
    case Unsearched::kRobotUnreachable: return "robot unreachable";
  }
  return "not searched";
}

void SearchEvidence::Searched(const std::string& waypoint_id, bool some_views_lost) {
  places_[waypoint_id] = std::nullopt;
  if (some_views_lost) partly_searched_.insert(waypoint_id);
  in_a_row_ = 0;
}

void SearchEvidence::NotSearched(const std::string& waypoint_id, Unsearched why) {
  auto [place, added] = places_.try_emplace(waypoint_id, why);
  if (!added && place->second.has_value()) place->second = why;  // a searched place stays so
  in_a_row_ = (in_a_row_ > 0 && last_ == why) ? in_a_row_ + 1 : 1;
  last_ = why;
}

int SearchEvidence::searched() const {
  return static_cast<int>(std::count_if(places_.begin(), places_.end(),
                                        [](const auto& place) { return !place.second; }));
}

namespace {

// Each cause with its count of places, the most frequent first (ties: the robot, navigation, the
// camera, perception).
std::vector<std::pair<Unsearched, int>> CountedCauses(
    const std::map<std::string, std::optional<Unsearched>>& places) {
  std::map<Unsearched, int> counts;
  for (const auto& [waypoint, why] : places)
    if (why.has_value()) ++counts[*why];
  std::vector<std::pair<Unsearched, int>> causes;
  for (Unsearched why : {Unsearched::kRobotUnreachable, Unsearched::kNotReached,
                         Unsearched::kNoImage, Unsearched::kNotRead})
    if (counts[why] > 0) causes.push_back({why, counts[why]});
  std::stable_sort(causes.begin(), causes.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return causes;
}

}  // namespace

std::string SearchEvidence::Causes() const {
  std::vector<std::string> parts;
  for (const auto& [why, count] : CountedCauses(places_))
    parts.push_back(absl::StrCat(UnsearchedReason(why), " at ", count, " of ", attempted(),
                                 attempted() == 1 ? " place" : " places"));
  return absl::StrJoin(parts, "; ");
}

std::string SearchEvidence::MainReason() const {
  const auto causes = CountedCauses(places_);
  return causes.empty() ? "" : UnsearchedReason(causes.front().first);
}

EndVerdict JudgeEnd(Ending ending, const SearchEvidence& evidence) {
  bool met = false;
  switch (ending) {
    case Ending::kGaveUp: met = true; break;
    case Ending::kBudget: met = evidence.not_searched() == 0 || evidence.searched() > 0; break;
    default: met = evidence.not_searched() == 0; break;
  }
  if (met) return {};
  return {false, evidence.Causes(), evidence.MainReason()};
}

}  // namespace losae::search
