// The one-line live display of an episode followed from a terminal (`losae find`, `losae episode
// --watch`): what it shows, cut to the terminal's width so that it never wraps, and which lines
// stay on screen when the next event overwrites them. Pure but for TerminalColumns.
#ifndef LOSAE_TOOLS_LOSAE_LIVE_LINE_H_
#define LOSAE_TOOLS_LOSAE_LIVE_LINE_H_

#include <string>

#include "losae/v1/orchestrator.pb.h"

namespace losae::cli {

// "45 s", "4 min".
std::string Minutes(double seconds);
// SUCCEEDED, NOT_FOUND, FAILED, CANCELLED.
bool IsFinal(v1::EpisodeState state);

// The width of the terminal on stderr; else $COLUMNS; else 80.
int TerminalColumns();

// The event's line: state, stop, probability searched, metres walked, the ETA (median and p90)
// while the episode runs, then its message; at most columns - 1 characters (UTF-8 code points),
// so the cursor never moves to a next line.
std::string LiveLine(const v1::EpisodeEvent& event, int columns);

// Whether the line of an event in state `shown` stays on screen when an event in `next` follows:
// the plan, the find and its grasp are kept; the walk, the looks and the walk home overwrite each
// other on one line.
bool KeepsLine(v1::EpisodeState shown, v1::EpisodeState next);

// At most `columns` code points of `text`, never cutting one in two.
std::string FitColumns(const std::string& text, int columns);

}  // namespace losae::cli

#endif  // LOSAE_TOOLS_LOSAE_LIVE_LINE_H_
