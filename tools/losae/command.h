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

// Where a command's flags come from besides its command line: LOSAE_CLI_<FLAG> for the commands
// that talk to the orchestrator (LOSAE_CLI_ADDR, LOSAE_CLI_TOKEN_FILE: one robot's API for all of
// them), LOSAE_CLI_<COMMAND>_<FLAG> for the others (LOSAE_CLI_PLAN_ADDR is the planner's,
// LOSAE_CLI_ROBOT_ADDR the robot's). Never LOSAE_<FLAG>: those configure the servers, and in a
// server's container LOSAE_TLS_CERT is the server's own certificate.
inline constexpr char kOrchestratorCommandsEnvPrefix[] = "LOSAE_CLI_";
std::string CommandEnvPrefix(const std::string& command);  // "plan" → "LOSAE_CLI_PLAN_"

// A subcommand's flags from the environment under `env_prefix`, then `args` (flag beats
// variable); the positional arguments, or the parse error. After --help it prints the help (each
// flag with its variable) and sets `*help`: the command then returns 0.
absl::StatusOr<std::vector<std::string>> ParseCommandFlags(config::FlagSet& flags,
                                                           const CommandArgs& args,
                                                           const std::string& env_prefix,
                                                           bool* help);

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
