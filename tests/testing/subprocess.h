// A child process with its stderr (and stdout) captured line by line, for integration tests that
// start the real binaries.
#ifndef LOSAE_TESTS_TESTING_SUBPROCESS_H_
#define LOSAE_TESTS_TESTING_SUBPROCESS_H_

#include <sys/types.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace losae::testing {

class ChildProcess {
 public:
  // argv[0] is the executable path. `env` entries "NAME=value" are added to the environment.
  static absl::StatusOr<ChildProcess> Start(const std::vector<std::string>& argv,
                                            const std::vector<std::string>& env = {});
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) = delete;
  ChildProcess(const ChildProcess&) = delete;
  ~ChildProcess();  // SIGKILLs a child still running

  pid_t pid() const { return pid_; }

  // Reads stderr lines until `match` accepts one (returned) or the timeout passes.
  absl::StatusOr<std::string> WaitForLine(const std::function<bool(const std::string&)>& match,
                                          absl::Duration timeout);
  // Everything read from stderr so far (after draining what is available).
  std::string Output();

  void Signal(int signal_number);
  // Exit code, or nullopt if still running after `timeout`. A child killed by a signal returns
  // 128 + the signal number.
  std::optional<int> WaitExit(absl::Duration timeout);

 private:
  ChildProcess(pid_t pid, int output_fd) : pid_(pid), output_fd_(output_fd) {}
  bool ReadAvailable(absl::Duration wait);

  pid_t pid_ = -1;
  int output_fd_ = -1;
  std::string buffer_;   // unconsumed partial data
  std::string output_;   // everything read
  size_t consumed_ = 0;  // offset in output_ of the first line not yet returned by WaitForLine
  std::optional<int> exit_code_;
};

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs argv to completion (with a timeout) and captures its output.
CommandResult RunCommand(const std::vector<std::string>& argv,
                         absl::Duration timeout = absl::Seconds(30));

// A field of the first JSON log line whose "msg" equals `msg`, e.g. the port of "listening".
std::optional<long long> JsonLogInt(const std::string& line, const std::string& key);

// A LOSAE server binary started on free ports (--port=0 --metrics_port=0), ready once it logged
// "listening".
struct RunningService {
  ChildProcess process;
  int port = 0;
  int metrics_port = 0;
  std::string address() const;
};
absl::StatusOr<RunningService> StartService(const std::string& binary,
                                            const std::vector<std::string>& extra_args = {},
                                            absl::Duration timeout = absl::Seconds(20));

}  // namespace losae::testing

#endif  // LOSAE_TESTS_TESTING_SUBPROCESS_H_
