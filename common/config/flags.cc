#include "common/config/flags.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"

namespace losae::config {

EnvLookup ProcessEnvironment() {
  return [](const std::string& name) -> std::optional<std::string> {
    // Empty counts as unset: docker-compose's "${VAR:-}" passes optional settings through as "".
    const char* value = std::getenv(name.c_str());
    if (value == nullptr || *value == '\0') return std::nullopt;
    return std::string(value);
  };
}

std::string EnvVarName(absl::string_view flag_name, absl::string_view prefix) {
  std::string name = absl::StrCat(prefix, absl::AsciiStrToUpper(flag_name));
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name;
}

namespace {

std::string DurationText(absl::Duration d) { return absl::FormatDuration(d); }

absl::StatusOr<absl::Duration> ParseDurationValue(absl::string_view text) {
  absl::Duration d;
  if (absl::ParseDuration(text, &d)) return d;
  double seconds = 0;
  if (absl::SimpleAtod(text, &seconds) && std::isfinite(seconds)) return absl::Seconds(seconds);
  return absl::InvalidArgumentError("expected a duration such as 2s, 500ms or 1m");
}

absl::StatusOr<bool> ParseBoolValue(absl::string_view text) {
  const std::string lower = absl::AsciiStrToLower(text);
  if (lower == "1" || lower == "true" || lower == "yes" || lower == "on") return true;
  if (lower == "0" || lower == "false" || lower == "no" || lower == "off") return false;
  return absl::InvalidArgumentError("expected true or false");
}

}  // namespace

FlagSet::FlagSet(std::string program, std::string description)
    : program_(std::move(program)), description_(std::move(description)) {}

void FlagSet::Add(std::string name, Kind kind, void* target, std::string help,
                  std::string default_text) {
  flags_.push_back(Flag{std::move(name), kind, target, std::move(help), std::move(default_text)});
}

void FlagSet::AddString(std::string name, std::string* target, std::string help) {
  Add(std::move(name), Kind::kString, target, std::move(help), absl::StrCat("\"", *target, "\""));
}
void FlagSet::AddSecret(std::string name, std::string* target, std::string help) {
  Add(std::move(name), Kind::kSecret, target, std::move(help), "(secret)");
}
void FlagSet::AddInt(std::string name, int* target, std::string help) {
  Add(std::move(name), Kind::kInt, target, std::move(help), absl::StrCat(*target));
}
void FlagSet::AddUint64(std::string name, uint64_t* target, std::string help) {
  Add(std::move(name), Kind::kUint64, target, std::move(help), absl::StrCat(*target));
}
void FlagSet::AddDouble(std::string name, double* target, std::string help) {
  Add(std::move(name), Kind::kDouble, target, std::move(help), absl::StrCat(*target));
}
void FlagSet::AddBool(std::string name, bool* target, std::string help) {
  Add(std::move(name), Kind::kBool, target, std::move(help), *target ? "true" : "false");
}
void FlagSet::AddDuration(std::string name, absl::Duration* target, std::string help) {
  Add(std::move(name), Kind::kDuration, target, std::move(help), DurationText(*target));
}
void FlagSet::AddStringList(std::string name, std::vector<std::string>* target, std::string help) {
  Add(std::move(name), Kind::kStringList, target, std::move(help),
      absl::StrCat("\"", absl::StrJoin(*target, ","), "\""));
}

FlagSet::Flag* FlagSet::Find(absl::string_view name) {
  for (Flag& flag : flags_) {
    if (flag.name == name) return &flag;
  }
  return nullptr;
}

absl::Status FlagSet::Apply(Flag& flag, absl::string_view value, absl::string_view origin) {
  auto bad = [&](absl::string_view why) {
    const std::string shown =
        flag.kind == Kind::kSecret ? "(secret)" : absl::StrCat("\"", value, "\"");
    return absl::InvalidArgumentError(
        absl::StrCat("invalid value ", shown, " for --", flag.name, " (from ", origin, "): ", why));
  };
  switch (flag.kind) {
    case Kind::kString:
    case Kind::kSecret:
      *static_cast<std::string*>(flag.target) = std::string(value);
      return absl::OkStatus();
    case Kind::kInt: {
      int v = 0;
      if (!absl::SimpleAtoi(value, &v)) return bad("expected an integer");
      *static_cast<int*>(flag.target) = v;
      return absl::OkStatus();
    }
    case Kind::kUint64: {
      uint64_t v = 0;
      if (!absl::SimpleAtoi(value, &v)) return bad("expected a non-negative integer");
      *static_cast<uint64_t*>(flag.target) = v;
      return absl::OkStatus();
    }
    case Kind::kDouble: {
      double v = 0;
      if (!absl::SimpleAtod(value, &v) || !std::isfinite(v)) return bad("expected a finite number");
      *static_cast<double*>(flag.target) = v;
      return absl::OkStatus();
    }
    case Kind::kBool: {
      absl::StatusOr<bool> v = ParseBoolValue(value);
      if (!v.ok()) return bad(v.status().message());
      *static_cast<bool*>(flag.target) = *v;
      return absl::OkStatus();
    }
    case Kind::kDuration: {
      absl::StatusOr<absl::Duration> v = ParseDurationValue(value);
      if (!v.ok()) return bad(v.status().message());
      *static_cast<absl::Duration*>(flag.target) = *v;
      return absl::OkStatus();
    }
    case Kind::kStringList: {
      auto* list = static_cast<std::vector<std::string>*>(flag.target);
      if (origin == "environment") {
        list->clear();
        for (absl::string_view part : absl::StrSplit(value, ',', absl::SkipWhitespace())) {
          list->push_back(std::string(absl::StripAsciiWhitespace(part)));
        }
        return absl::OkStatus();
      }
      if (!flag.list_reset) {
        list->clear();
        flag.list_reset = true;
      }
      list->push_back(std::string(value));
      return absl::OkStatus();
    }
  }
  return absl::InternalError("unhandled flag kind");
}

absl::StatusOr<std::vector<std::string>> FlagSet::Parse(int argc, const char* const* argv,
                                                        const EnvLookup& env) {
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  return Parse(args, env);
}

absl::StatusOr<std::vector<std::string>> FlagSet::Parse(const std::vector<std::string>& args,
                                                        const EnvLookup& env) {
  for (Flag& flag : flags_) {
    if (!use_environment_) break;
    const std::string variable = EnvVarName(flag.name, env_prefix_);
    std::optional<std::string> value = env(variable);
    if (!value.has_value()) continue;
    absl::Status status = Apply(flag, *value, "environment");
    if (!status.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(status.message(), " [", variable, "]"));
    }
  }

  std::vector<std::string> positional;
  for (size_t i = 0; i < args.size(); ++i) {
    absl::string_view arg = args[i];
    if (arg == "--") {
      positional.insert(positional.end(), args.begin() + static_cast<long>(i) + 1, args.end());
      break;
    }
    if (arg == "--help" || arg == "-h" || arg == "-help") {
      help_requested_ = true;
      continue;
    }
    if (arg.size() < 2 || arg[0] != '-' || arg == "-") {
      positional.emplace_back(arg);
      continue;
    }
    absl::string_view body = arg;
    if (!absl::ConsumePrefix(&body, "--")) absl::ConsumePrefix(&body, "-");
    std::optional<absl::string_view> inline_value;
    if (size_t eq = body.find('='); eq != absl::string_view::npos) {
      inline_value = body.substr(eq + 1);
      body = body.substr(0, eq);
    }
    Flag* flag = Find(body);
    if (flag == nullptr && !inline_value.has_value() && absl::StartsWith(body, "no")) {
      Flag* negated = Find(body.substr(2));
      if (negated != nullptr && negated->kind == Kind::kBool) {
        *static_cast<bool*>(negated->target) = false;
        continue;
      }
    }
    if (flag == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("unknown flag --", body, " (see --help)"));
    }
    std::string value;
    if (inline_value.has_value()) {
      value = std::string(*inline_value);
    } else if (flag->kind == Kind::kBool) {
      value = "true";
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      return absl::InvalidArgumentError(absl::StrCat("flag --", flag->name, " needs a value"));
    }
    absl::Status status = Apply(*flag, value, "command line");
    if (!status.ok()) return status;
  }
  return positional;
}

std::string FlagSet::Help() const {
  std::string out = absl::StrCat("usage: ", program_, " [flags]\n", description_, "\n\nflags:\n");
  for (const Flag& flag : flags_) {
    absl::StrAppend(
        &out, "  --", flag.name, "  (",
        use_environment_ ? absl::StrCat("env ", EnvVarName(flag.name, env_prefix_), ", ") : "",
        "default ", flag.default_text, ")\n      ", flag.help, "\n");
  }
  absl::StrAppend(&out, "  --help\n      show this help\n");
  return out;
}

std::vector<std::string> ParseOrExit(FlagSet& flags, int argc, const char* const* argv) {
  absl::StatusOr<std::vector<std::string>> positional = flags.Parse(argc, argv);
  if (flags.help_requested()) {
    std::fputs(flags.Help().c_str(), stdout);
    std::exit(0);
  }
  if (!positional.ok()) {
    std::fprintf(stderr, "%s: %s\n", argc > 0 ? argv[0] : "losae",
                 std::string(positional.status().message()).c_str());
    std::exit(2);
  }
  return *std::move(positional);
}

}  // namespace losae::config
