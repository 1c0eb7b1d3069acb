#include "tools/losae/command.h"

#include <cstdio>
#include <optional>

namespace losae::cli {

absl::StatusOr<std::vector<std::string>> ParseCommandFlags(config::FlagSet& flags,
                                                           const CommandArgs& args, bool* help) {
  flags.IgnoreEnvironment();
  absl::StatusOr<std::vector<std::string>> positional = flags.Parse(args);
  *help = flags.help_requested();
  if (*help) std::fputs(flags.Help().c_str(), stdout);
  return positional;
}

}  // namespace losae::cli
