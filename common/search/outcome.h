// What a search that did not find its target may say: NOT_FOUND only on evidence. A stop counts
// as searched when the robot reached it, took its images and perception read them; a stop it
// could not reach, or where the camera or the detector gave nothing, was not searched, and a
// search whose coverage rests on such stops could not search. The orchestrator and the
// evaluation's offline episodes judge by this one rule.
#ifndef LOSAE_COMMON_SEARCH_OUTCOME_H_
#define LOSAE_COMMON_SEARCH_OUTCOME_H_

#include <map>
#include <optional>
#include <set>
#include <string>

#include "common/search/search_policy.h"

namespace losae::search {

// Why a stop the search went for was not searched.
enum class Unsearched {
  kNotReached,        // navigation to it failed
  kNoImage,           // the robot reached it, but every capture failed
  kNotRead,           // images were taken, but perception read none of them
  kRobotUnreachable,  // the robot's services could not be reached at all
};

// Place by place, what the search could and could not do: a place searched at any visit is
// searched; one whose every visit failed counts with the reason of its last.
class SearchEvidence {
 public:
  void Searched(const std::string& waypoint_id, bool some_views_lost);
  void NotSearched(const std::string& waypoint_id, Unsearched why);

  int searched() const;
  // Searched, but some of their views were lost (a capture or a detection failed).
  int partly_searched() const { return static_cast<int>(partly_searched_.size()); }
  int not_searched() const { return attempted() - searched(); }
  int attempted() const { return static_cast<int>(places_.size()); }
  // Visits in a row that searched nothing, all for the same reason as the last.
  int not_searched_in_a_row() const { return in_a_row_; }
  Unsearched last_reason() const { return last_; }

  // "navigation failed at 3 of 7 places", "camera unavailable at 2 of 7 places", joined by "; "
  // when there are several causes; empty when every place was searched.
  std::string Causes() const;
  // The short reason of the most frequent cause (Episode.failure_reason): "navigation failed",
  // "camera unavailable", "perception unavailable", "robot unreachable".
  std::string MainReason() const;

 private:
  // waypoint → nullopt once searched, else the last reason it was not.
  std::map<std::string, std::optional<Unsearched>> places_;
  std::set<std::string> partly_searched_;
  int in_a_row_ = 0;
  Unsearched last_ = Unsearched::kNotReached;
};

const char* UnsearchedReason(Unsearched why);

struct EndVerdict {
  bool not_found = true;  // else the search failed
  std::string cause;           // when failed: what kept it from searching (SearchEvidence::Causes)
  std::string failure_reason;  // when failed: SearchEvidence::MainReason
};

// How a search that ended without the target (`ending`, the policy's) ends: NOT_FOUND when the
// rule it ended on is met by searched places: the coverage (every place it asks for) and the stop
// limit with no place left unsearched on the way, the give-up mass (counted over searched places
// only); or when the request's budget is spent (unless every place tried failed). FAILED
// otherwise.
EndVerdict JudgeEnd(Ending ending, const SearchEvidence& evidence);

}  // namespace losae::search

#endif  // LOSAE_COMMON_SEARCH_OUTCOME_H_
