#include "absl/strings/string_view.h"
#include "common/logging/log.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "nlohmann/json.hpp"

namespace losae::log {
namespace {

std::string Quote(absl::string_view text) {
  // Invalid UTF-8 is replaced rather than thrown on: a log line must never take the process down.
  return nlohmann::json(std::string(text)).dump(-1, ' ', false,
                                                nlohmann::json::error_handler_t::replace);
}

std::string NumberJson(double value) {
  if (!std::isfinite(value)) return Quote(absl::StrCat(value));
  return nlohmann::json(value).dump();
}

struct State {
  std::mutex mu;
  std::string service = "losae";
  std::string* sink = nullptr;
};

State& GetState() {
  static State* state = new State();
  return *state;
}

std::atomic<int> min_level{static_cast<int>(Level::kInfo)};

}  // namespace

absl::StatusOr<Level> ParseLevel(absl::string_view name) {
  const std::string lower = absl::AsciiStrToLower(name);
  if (lower == "debug") return Level::kDebug;
  if (lower == "info") return Level::kInfo;
  if (lower == "warning" || lower == "warn") return Level::kWarning;
  if (lower == "error") return Level::kError;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown log level \"", name, "\" (expected debug, info, warning or error)"));
}

absl::string_view LevelName(Level level) {
  switch (level) {
    case Level::kDebug:
      return "debug";
    case Level::kInfo:
      return "info";
    case Level::kWarning:
      return "warning";
    case Level::kError:
      return "error";
  }
  return "info";
}

Field::Field(absl::string_view key, absl::string_view value) : key_(key), json_(Quote(value)) {}
Field::Field(absl::string_view key, const char* value)
    : Field(key, absl::string_view(value == nullptr ? "" : value)) {}
Field::Field(absl::string_view key, const std::string& value)
    : Field(key, absl::string_view(value)) {}
Field::Field(absl::string_view key, int value) : key_(key), json_(absl::StrCat(value)) {}
Field::Field(absl::string_view key, long value) : key_(key), json_(absl::StrCat(value)) {}
Field::Field(absl::string_view key, long long value) : key_(key), json_(absl::StrCat(value)) {}
Field::Field(absl::string_view key, unsigned value) : key_(key), json_(absl::StrCat(value)) {}
Field::Field(absl::string_view key, unsigned long value) : key_(key), json_(absl::StrCat(value)) {}
Field::Field(absl::string_view key, unsigned long long value)
    : key_(key), json_(absl::StrCat(value)) {}
Field::Field(absl::string_view key, double value) : key_(key), json_(NumberJson(value)) {}
Field::Field(absl::string_view key, bool value) : key_(key), json_(value ? "true" : "false") {}
Field::Field(absl::string_view key, const absl::Status& status)
    : key_(key), json_(Quote(status.ToString())) {}

void SetServiceName(absl::string_view service) {
  State& state = GetState();
  std::lock_guard<std::mutex> lock(state.mu);
  state.service = std::string(service);
}

void SetMinLevel(Level level) { min_level.store(static_cast<int>(level)); }
Level MinLevel() { return static_cast<Level>(min_level.load()); }

void SetSinkForTesting(std::string* sink) {
  State& state = GetState();
  std::lock_guard<std::mutex> lock(state.mu);
  state.sink = sink;
}

std::string FormatLine(Level level, absl::string_view msg, std::initializer_list<Field> fields) {
  std::string service;
  {
    State& state = GetState();
    std::lock_guard<std::mutex> lock(state.mu);
    service = state.service;
  }
  std::string line = absl::StrCat(
      "{\"ts\":", Quote(absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(), absl::UTCTimeZone())),
      ",\"level\":\"", LevelName(level), "\",\"service\":", Quote(service), ",\"msg\":", Quote(msg));
  for (const Field& field : fields) {
    absl::StrAppend(&line, ",", Quote(field.key()), ":", field.json());
  }
  line.push_back('}');
  return line;
}

void Write(Level level, absl::string_view msg, std::initializer_list<Field> fields) {
  if (static_cast<int>(level) < min_level.load()) return;
  std::string line = FormatLine(level, msg, fields);
  line.push_back('\n');
  State& state = GetState();
  std::lock_guard<std::mutex> lock(state.mu);
  if (state.sink != nullptr) {
    state.sink->append(line);
    return;
  }
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fflush(stderr);
}

}  // namespace losae::log
