#include "tools/losae/command.h"

#include <cstdio>
#include <optional>

#include "absl/strings/str_cat.h"

namespace losae::cli {

std::string CommandEnvPrefix(const std::string& command) {
  return config::EnvVarName(command, absl::StrCat(kOrchestratorCommandsEnvPrefix)) + "_";
}

absl::StatusOr<std::vector<std::string>> ParseCommandFlags(config::FlagSet& flags,
                                                           const CommandArgs& args,
                                                           const std::string& env_prefix,
                                                           bool* help) {
  flags.SetEnvironmentPrefix(env_prefix);
  absl::StatusOr<std::vector<std::string>> positional = flags.Parse(args);
  *help = flags.help_requested();
  if (*help) std::fputs(flags.Help().c_str(), stdout);
  return positional;
}

}  // namespace losae::cli
