#include "tests/testing/subprocess.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "nlohmann/json.hpp"

namespace losae::testing {

absl::StatusOr<ChildProcess> ChildProcess::Start(const std::vector<std::string>& argv,
                                                 const std::vector<std::string>& env) {
  if (argv.empty()) return absl::InvalidArgumentError("empty argv");
  int fds[2];
  if (pipe(fds) != 0) return absl::InternalError(absl::StrCat("pipe: ", std::strerror(errno)));
  const pid_t pid = fork();
  if (pid < 0) return absl::InternalError(absl::StrCat("fork: ", std::strerror(errno)));
  if (pid == 0) {
    // The test runner may block signals; the child must get SIGTERM like a real service.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    dup2(fds[1], STDERR_FILENO);
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    for (const std::string& entry : env) putenv(strdup(entry.c_str()));
    std::vector<char*> args;
    for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "execv %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  return ChildProcess(pid, fds[0]);
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(other.pid_),
      output_fd_(other.output_fd_),
      buffer_(std::move(other.buffer_)),
      output_(std::move(other.output_)),
      consumed_(other.consumed_),
      exit_code_(other.exit_code_) {
  other.pid_ = -1;
  other.output_fd_ = -1;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exit_code_.has_value()) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  if (output_fd_ >= 0) close(output_fd_);
}

bool ChildProcess::ReadAvailable(absl::Duration wait) {
  if (output_fd_ < 0) return false;
  pollfd pfd{output_fd_, POLLIN, 0};
  const int ready = poll(&pfd, 1, static_cast<int>(absl::ToInt64Milliseconds(wait)));
  if (ready <= 0) return false;
  char chunk[4096];
  bool got = false;
  while (true) {
    const ssize_t n = read(output_fd_, chunk, sizeof(chunk));
    if (n <= 0) break;
    output_.append(chunk, static_cast<size_t>(n));
    got = true;
  }
  return got;
}

absl::StatusOr<std::string> ChildProcess::WaitForLine(
    const std::function<bool(const std::string&)>& match, absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  while (true) {
    size_t newline;
    while ((newline = output_.find('\n', consumed_)) != std::string::npos) {
      std::string line = output_.substr(consumed_, newline - consumed_);
      consumed_ = newline + 1;
      if (match(line)) return line;
    }
    const absl::Duration left = deadline - absl::Now();
    if (left <= absl::ZeroDuration()) {
      return absl::DeadlineExceededError(
          absl::StrCat("no matching line within ", absl::FormatDuration(timeout),
                       "; output so far:\n", output_));
    }
    if (!ReadAvailable(std::min(left, absl::Milliseconds(50)))) {
      if (WaitExit(absl::ZeroDuration()).has_value() && !ReadAvailable(absl::ZeroDuration())) {
        return absl::FailedPreconditionError(
            absl::StrCat("process exited with ", *exit_code_, "; output:\n", output_));
      }
    }
  }
}

std::string ChildProcess::Output() {
  ReadAvailable(absl::Milliseconds(10));
  return output_;
}

void ChildProcess::Signal(int signal_number) {
  if (pid_ > 0 && !exit_code_.has_value()) kill(pid_, signal_number);
}

std::optional<int> ChildProcess::WaitExit(absl::Duration timeout) {
  if (exit_code_.has_value()) return exit_code_;
  const absl::Time deadline = absl::Now() + timeout;
  while (true) {
    int status = 0;
    const pid_t done = waitpid(pid_, &status, WNOHANG);
    if (done == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return exit_code_;
    }
    if (absl::Now() >= deadline) return std::nullopt;
    ReadAvailable(absl::Milliseconds(20));
  }
}

CommandResult RunCommand(const std::vector<std::string>& argv, absl::Duration timeout) {
  CommandResult result;
  absl::StatusOr<ChildProcess> child = ChildProcess::Start(argv);
  if (!child.ok()) {
    result.output = std::string(child.status().message());
    return result;
  }
  std::optional<int> code = child->WaitExit(timeout);
  result.output = child->Output();
  result.exit_code = code.has_value() ? *code : -1;
  return result;
}

std::optional<long long> JsonLogInt(const std::string& line, const std::string& key) {
  nlohmann::json parsed = nlohmann::json::parse(line, nullptr, false);
  if (parsed.is_discarded() || !parsed.is_object()) return std::nullopt;
  auto it = parsed.find(key);
  if (it == parsed.end() || !it->is_number_integer()) return std::nullopt;
  return it->get<long long>();
}

std::string RunningService::address() const { return absl::StrCat("127.0.0.1:", port); }

absl::StatusOr<RunningService> StartService(const std::string& binary,
                                            const std::vector<std::string>& extra_args,
                                            absl::Duration timeout) {
  std::vector<std::string> argv = {binary, "--port=0", "--metrics_port=0"};
  argv.insert(argv.end(), extra_args.begin(), extra_args.end());
  absl::StatusOr<ChildProcess> process = ChildProcess::Start(argv);
  if (!process.ok()) return process.status();
  absl::StatusOr<std::string> line = process->WaitForLine(
      [](const std::string& l) { return l.find("\"msg\":\"listening\"") != std::string::npos; },
      timeout);
  if (!line.ok()) return line.status();
  RunningService service{*std::move(process), 0, 0};
  service.port = static_cast<int>(JsonLogInt(*line, "port").value_or(0));
  service.metrics_port = static_cast<int>(JsonLogInt(*line, "metrics_port").value_or(0));
  if (service.port <= 0) {
    return absl::InternalError(absl::StrCat("no port in the listening line: ", *line));
  }
  return service;
}

}  // namespace losae::testing
