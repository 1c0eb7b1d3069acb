// A subcommand group of the losae CLI: receives the arguments after its name, returns the exit
// code.
#ifndef LOSAE_TOOLS_LOSAE_COMMAND_H_
#define LOSAE_TOOLS_LOSAE_COMMAND_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/config/flags.h"

namespace losae::cli {

using CommandArgs = std::vector<std::string>;

// A subcommand's flags from `args` alone (LOSAE_* variables configure the servers, not the CLI);
// the positional arguments, or the parse error. After --help it prints the help and sets `*help`:
// the command then returns 0.
absl::StatusOr<std::vector<std::string>> ParseCommandFlags(config::FlagSet& flags,
                                                           const CommandArgs& args, bool* help);

// `losae world check FILE [--json]`.
int RunWorldCommand(const CommandArgs& args);
// `losae plan --world FILE --scores FILE.json --start ID ...`.
int RunPlanCommand(const CommandArgs& args);
// `losae score --target T --seen "a,b"` and `losae score --world FILE --trials`.
int RunScoreCommand(const CommandArgs& args);
// `losae robot status|navigate WAYPOINT|capture --out DIR`.
int RunRobotCommand(const CommandArgs& args);
// `losae detect IMAGE [--depth D --intrinsics fx,fy,cx,cy | --camera F] [--out annotated.png]`.
int RunDetectCommand(const CommandArgs& args);
// `losae explore|find|episodes|episode|objects|forget|cancel` against losae-orchestrator.
int RunOrchestratorCommand(const std::string& verb, const CommandArgs& args);
// `losae sim place --world F --trial N | truth` against losae-spot-sim.
int RunSimCommand(const CommandArgs& args);

}  // namespace losae::cli

#endif  // LOSAE_TOOLS_LOSAE_COMMAND_H_
