// The CLI's live line: one terminal line that never wraps, with the ETA, and the lines kept.
#include "tools/losae/live_line.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

int CodePoints(const std::string& s) {
  int n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

TEST(LiveLineTest, ShowsTheEtaAndNeverReachesTheTerminalsLastColumn) {
  v1::EpisodeEvent event;
  event.set_state(v1::EPISODE_STATE_NAVIGATING);
  event.set_stop_index(3);
  event.set_stop_count(9);
  event.set_progress(0.42);
  event.set_distance_walked(61.4);
  event.set_seconds_left(130);
  event.set_seconds_left_p90(300);
  event.set_message("walking to w17 (the wash station, 14 m) — the bucket’s stop, 0.18 likely");
  const std::string wide = LiveLine(event, 200);
  EXPECT_THAT(wide, HasSubstr("NAVIGATING"));
  EXPECT_THAT(wide, HasSubstr("stop 3/9"));
  EXPECT_THAT(wide, HasSubstr("42%"));
  EXPECT_THAT(wide, HasSubstr("~2 min left (at most 5 min)"));
  EXPECT_THAT(wide, HasSubstr("0.18 likely"));
  for (int columns : {40, 80, 100}) {
    const std::string line = LiveLine(event, columns);
    EXPECT_EQ(CodePoints(line), columns - 1) << line;  // cut, and never inside a character
    EXPECT_EQ(line.find('\n'), std::string::npos);
  }
  // Over: no ETA.
  event.set_state(v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_THAT(LiveLine(event, 200), Not(HasSubstr("left")));
}

TEST(LiveLineTest, ThePlanTheFindAndTheGraspStayTheWalkHomeIsOneLine) {
  EXPECT_TRUE(KeepsLine(v1::EPISODE_STATE_PLANNING, v1::EPISODE_STATE_NAVIGATING));
  EXPECT_TRUE(KeepsLine(v1::EPISODE_STATE_APPROACHING, v1::EPISODE_STATE_GRASPING));
  EXPECT_TRUE(KeepsLine(v1::EPISODE_STATE_GRASPING, v1::EPISODE_STATE_RETURNING));
  EXPECT_FALSE(KeepsLine(v1::EPISODE_STATE_RETURNING, v1::EPISODE_STATE_RETURNING));
  EXPECT_FALSE(KeepsLine(v1::EPISODE_STATE_NAVIGATING, v1::EPISODE_STATE_SCANNING));
  EXPECT_FALSE(KeepsLine(v1::EPISODE_STATE_SCANNING, v1::EPISODE_STATE_NAVIGATING));
  EXPECT_FALSE(KeepsLine(v1::EPISODE_STATE_APPROACHING, v1::EPISODE_STATE_APPROACHING));
}

TEST(LiveLineTest, FitColumnsCutsBetweenCharacters) {
  EXPECT_EQ(FitColumns("abc", 5), "abc");
  EXPECT_EQ(FitColumns("abcdef", 3), "abc");
  EXPECT_EQ(FitColumns("ab°c", 3), "ab°");
  EXPECT_EQ(FitColumns("", 3), "");
}

}  // namespace
}  // namespace losae::cli
