// Command-line flags bound to the fields of a configuration struct. Every flag --name also reads
// the environment variable LOSAE_NAME (upper case, '-' → '_'); precedence: flag > environment >
// default. An empty variable counts as unset.
#ifndef LOSAE_COMMON_CONFIG_FLAGS_H_
#define LOSAE_COMMON_CONFIG_FLAGS_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace losae::config {

// Reads an environment variable; injectable so tests need not touch the process environment.
using EnvLookup = std::function<std::optional<std::string>(const std::string& name)>;
EnvLookup ProcessEnvironment();

// "port" → "LOSAE_PORT" (or, with another prefix, "LOSAE_CLI_PORT").
std::string EnvVarName(absl::string_view flag_name, absl::string_view prefix = "LOSAE_");

class FlagSet {
 public:
  FlagSet(std::string program, std::string description);

  void AddString(std::string name, std::string* target, std::string help);
  // Like AddString, but the value never appears in --help or error messages.
  void AddSecret(std::string name, std::string* target, std::string help);
  void AddInt(std::string name, int* target, std::string help);
  void AddUint64(std::string name, uint64_t* target, std::string help);
  void AddDouble(std::string name, double* target, std::string help);
  void AddBool(std::string name, bool* target, std::string help);
  // Accepts "2s", "500ms", "1m30s" or a plain number of seconds.
  void AddDuration(std::string name, absl::Duration* target, std::string help);
  // Repeatable flag; the environment variable holds a comma-separated list.
  void AddStringList(std::string name, std::vector<std::string>* target, std::string help);

  // Applies the environment, then argv[1..]. Returns the positional arguments. "--" ends flags.
  absl::StatusOr<std::vector<std::string>> Parse(int argc, const char* const* argv,
                                                 const EnvLookup& env = ProcessEnvironment());
  absl::StatusOr<std::vector<std::string>> Parse(const std::vector<std::string>& args,
                                                 const EnvLookup& env = ProcessEnvironment());

  // Flags only from the command line: the environment is not read and the help names no variable.
  void IgnoreEnvironment() { use_environment_ = false; }
  // The variables' prefix: a client tool's own ("LOSAE_CLI_"), so that it does not take the
  // LOSAE_* settings of a server running in the same environment (its certificate, its port).
  void SetEnvironmentPrefix(std::string prefix) { env_prefix_ = std::move(prefix); }

  bool help_requested() const { return help_requested_; }
  std::string Help() const;

 private:
  enum class Kind { kString, kSecret, kInt, kUint64, kDouble, kBool, kDuration, kStringList };
  struct Flag {
    std::string name;
    Kind kind;
    void* target;
    std::string help;
    std::string default_text;
    bool list_reset = false;  // A list flag given on the command line replaces the env value once.
  };

  void Add(std::string name, Kind kind, void* target, std::string help, std::string default_text);
  Flag* Find(absl::string_view name);
  absl::Status Apply(Flag& flag, absl::string_view value, absl::string_view origin);

  std::string program_;
  std::string description_;
  std::vector<Flag> flags_;
  bool help_requested_ = false;
  bool use_environment_ = true;
  std::string env_prefix_ = "LOSAE_";
};

// Parses; on --help prints the help to stdout and exits 0; on an error prints it with a hint to
// stderr and exits 2. Returns the positional arguments.
std::vector<std::string> ParseOrExit(FlagSet& flags, int argc, const char* const* argv);

}  // namespace losae::config

#endif  // LOSAE_COMMON_CONFIG_FLAGS_H_
