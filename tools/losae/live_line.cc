#include "tools/losae/live_line.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdlib>

#include "absl/strings/str_format.h"

namespace losae::cli {
std::string Minutes(double seconds) {
  return seconds < 90 ? absl::StrFormat("%.0f s", seconds)
                      : absl::StrFormat("%.0f min", seconds / 60);
}

bool IsFinal(v1::EpisodeState state) {
  return state == v1::EPISODE_STATE_SUCCEEDED || state == v1::EPISODE_STATE_NOT_FOUND ||
         state == v1::EPISODE_STATE_FAILED || state == v1::EPISODE_STATE_CANCELLED;
}

int TerminalColumns() {
  winsize size{};
  if (isatty(STDERR_FILENO) && ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0)
    return size.ws_col;
  if (const char* columns = std::getenv("COLUMNS")) {
    const int n = std::atoi(columns);
    if (n > 0) return n;
  }
  return 80;
}

std::string FitColumns(const std::string& text, int columns) {
  int points = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    // A code point starts at every byte that is not a UTF-8 continuation byte.
    if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80 && points++ == columns)
      return text.substr(0, i);
  }
  return text;
}

std::string LiveLine(const v1::EpisodeEvent& event, int columns) {
  const std::string state =
      v1::EpisodeState_Name(event.state()).substr(sizeof("EPISODE_STATE_") - 1);
  std::string line =
      absl::StrFormat("  %-11s stop %d/%d  %3.0f%%  %.0f m", state, event.stop_index(),
                      event.stop_count(), 100 * event.progress(), event.distance_walked());
  if (event.has_seconds_left() && !IsFinal(event.state())) {
    line += absl::StrFormat("  ~%s left", Minutes(event.seconds_left()));
    if (event.has_seconds_left_p90())
      line += absl::StrFormat(" (at most %s)", Minutes(event.seconds_left_p90()));
  }
  if (!event.message().empty()) line += "  " + event.message();
  return FitColumns(line, columns - 1);
}

bool KeepsLine(v1::EpisodeState shown, v1::EpisodeState next) {
  if (shown == next) return false;
  return shown == v1::EPISODE_STATE_PLANNING || shown == v1::EPISODE_STATE_APPROACHING ||
         shown == v1::EPISODE_STATE_GRASPING;
}

}  // namespace losae::cli
