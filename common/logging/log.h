// JSON-lines logging: one object per line on stderr with ts, level, service, msg and fields.
#ifndef LOSAE_COMMON_LOGGING_LOG_H_
#define LOSAE_COMMON_LOGGING_LOG_H_

#include <cstdint>
#include <initializer_list>
#include <string>
#include "absl/strings/string_view.h"

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace losae::log {

enum class Level { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

absl::StatusOr<Level> ParseLevel(absl::string_view name);
absl::string_view LevelName(Level level);

// A key with an already-typed value; strings are JSON-escaped on output, numbers and bools are not.
class Field {
 public:
  Field(absl::string_view key, absl::string_view value);
  Field(absl::string_view key, const char* value);
  Field(absl::string_view key, const std::string& value);
  Field(absl::string_view key, int value);
  Field(absl::string_view key, long value);
  Field(absl::string_view key, long long value);
  Field(absl::string_view key, unsigned value);
  Field(absl::string_view key, unsigned long value);
  Field(absl::string_view key, unsigned long long value);
  Field(absl::string_view key, double value);
  Field(absl::string_view key, bool value);
  Field(absl::string_view key, const absl::Status& status);

  const std::string& key() const { return key_; }
  // The value as JSON text.
  const std::string& json() const { return json_; }

 private:
  std::string key_;
  std::string json_;
};

// Process-wide settings; call once from main before any threads log.
void SetServiceName(absl::string_view service);
void SetMinLevel(Level level);
Level MinLevel();
// Redirects output (tests); nullptr restores stderr. Not owned.
void SetSinkForTesting(std::string* sink);

// Formats one log line (without the trailing newline); exposed for tests.
std::string FormatLine(Level level, absl::string_view msg, std::initializer_list<Field> fields);

void Write(Level level, absl::string_view msg, std::initializer_list<Field> fields = {});

inline void Debug(absl::string_view msg, std::initializer_list<Field> fields = {}) {
  Write(Level::kDebug, msg, fields);
}
inline void Info(absl::string_view msg, std::initializer_list<Field> fields = {}) {
  Write(Level::kInfo, msg, fields);
}
inline void Warning(absl::string_view msg, std::initializer_list<Field> fields = {}) {
  Write(Level::kWarning, msg, fields);
}
inline void Error(absl::string_view msg, std::initializer_list<Field> fields = {}) {
  Write(Level::kError, msg, fields);
}

}  // namespace losae::log

#endif  // LOSAE_COMMON_LOGGING_LOG_H_
