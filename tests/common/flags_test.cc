#include "common/config/flags.h"

#include <map>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::config {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

EnvLookup FakeEnv(std::map<std::string, std::string> values) {
  return [values](const std::string& name) -> std::optional<std::string> {
    auto it = values.find(name);
    if (it == values.end()) return std::nullopt;
    return it->second;
  };
}

struct Settings {
  int port = 50054;
  std::string bind = "127.0.0.1";
  double weight = 1.0;
  bool verbose = false;
  absl::Duration timeout = absl::Seconds(2);
  uint64_t seed = 7;
  std::string api_key;
  std::vector<std::string> worlds;
};

FlagSet MakeFlags(Settings& s) {
  FlagSet flags("prog", "A test program.");
  flags.AddInt("port", &s.port, "gRPC port");
  flags.AddString("bind", &s.bind, "address");
  flags.AddDouble("score_weight", &s.weight, "lambda");
  flags.AddBool("verbose", &s.verbose, "chatty");
  flags.AddDuration("timeout", &s.timeout, "deadline");
  flags.AddUint64("seed", &s.seed, "seed");
  flags.AddSecret("api_key", &s.api_key, "key");
  flags.AddStringList("world", &s.worlds, "world files");
  return flags;
}

TEST(FlagsTest, DefaultsStayWithoutFlagsOrEnvironment) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  auto positional = flags.Parse(std::vector<std::string>{}, FakeEnv({}));
  ASSERT_TRUE(positional.ok());
  EXPECT_TRUE(positional->empty());
  EXPECT_EQ(s.port, 50054);
  EXPECT_EQ(s.timeout, absl::Seconds(2));
}

TEST(FlagsTest, FlagsOverrideEnvironmentWhichOverridesDefaults) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  auto positional = flags.Parse(
      {"--port=1234", "file.json", "--timeout", "500ms", "--verbose", "--seed=9"},
      FakeEnv({{"LOSAE_PORT", "999"}, {"LOSAE_BIND", "0.0.0.0"}, {"LOSAE_SCORE_WEIGHT", "0.5"}}));
  ASSERT_TRUE(positional.ok()) << positional.status();
  EXPECT_THAT(*positional, ElementsAre("file.json"));
  EXPECT_EQ(s.port, 1234);
  EXPECT_EQ(s.bind, "0.0.0.0");
  EXPECT_DOUBLE_EQ(s.weight, 0.5);
  EXPECT_TRUE(s.verbose);
  EXPECT_EQ(s.timeout, absl::Milliseconds(500));
  EXPECT_EQ(s.seed, 9u);
}

TEST(FlagsTest, BoolsAcceptNegationAndValues) {
  Settings s;
  s.verbose = true;
  FlagSet flags = MakeFlags(s);
  ASSERT_TRUE(flags.Parse({"--noverbose"}, FakeEnv({})).ok());
  EXPECT_FALSE(s.verbose);
  ASSERT_TRUE(flags.Parse({"--verbose=yes"}, FakeEnv({})).ok());
  EXPECT_TRUE(s.verbose);
}

TEST(FlagsTest, ListsRepeatOrComeCommaSeparatedFromTheEnvironment) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  ASSERT_TRUE(flags.Parse({}, FakeEnv({{"LOSAE_WORLD", "a.json, b.json"}})).ok());
  EXPECT_THAT(s.worlds, ElementsAre("a.json", "b.json"));
  Settings t;
  FlagSet more = MakeFlags(t);
  ASSERT_TRUE(
      more.Parse({"--world", "x.json", "--world=y.json"}, FakeEnv({{"LOSAE_WORLD", "a.json"}}))
          .ok());
  EXPECT_THAT(t.worlds, ElementsAre("x.json", "y.json"));
}

TEST(FlagsTest, DurationsAcceptPlainSeconds) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  ASSERT_TRUE(flags.Parse({"--timeout=1.5"}, FakeEnv({})).ok());
  EXPECT_EQ(s.timeout, absl::Milliseconds(1500));
}

TEST(FlagsTest, ErrorsNameTheFlagAndTheOrigin) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  auto unknown = flags.Parse({"--nope=1"}, FakeEnv({}));
  EXPECT_THAT(std::string(unknown.status().message()), HasSubstr("unknown flag --nope"));
  auto bad_int = flags.Parse({"--port=abc"}, FakeEnv({}));
  EXPECT_THAT(std::string(bad_int.status().message()),
              HasSubstr("invalid value \"abc\" for --port (from command line)"));
  auto bad_env = flags.Parse({}, FakeEnv({{"LOSAE_SCORE_WEIGHT", "nan"}}));
  EXPECT_THAT(std::string(bad_env.status().message()), HasSubstr("LOSAE_SCORE_WEIGHT"));
  auto missing = flags.Parse({"--bind"}, FakeEnv({}));
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("--bind needs a value"));
  auto bad_duration = flags.Parse({"--timeout=soon"}, FakeEnv({}));
  EXPECT_EQ(bad_duration.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(FlagsTest, SecretsNeverAppearInHelpOrErrors) {
  Settings s;
  s.api_key = "sk-do-not-print";
  FlagSet flags = MakeFlags(s);
  EXPECT_THAT(flags.Help(), Not(HasSubstr("sk-do-not-print")));
  EXPECT_THAT(flags.Help(), HasSubstr("LOSAE_API_KEY"));
  ASSERT_TRUE(flags.Parse({"--api_key=sk-new"}, FakeEnv({})).ok());
  EXPECT_EQ(s.api_key, "sk-new");
}

TEST(FlagsTest, HelpListsEveryFlagWithItsEnvironmentVariableAndDefault) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  ASSERT_TRUE(flags.Parse({"--help"}, FakeEnv({})).ok());
  EXPECT_TRUE(flags.help_requested());
  const std::string help = flags.Help();
  EXPECT_THAT(help, HasSubstr("--port  (env LOSAE_PORT, default 50054)"));
  EXPECT_THAT(help, HasSubstr("--timeout  (env LOSAE_TIMEOUT, default 2s)"));
  EXPECT_THAT(help, HasSubstr("A test program."));
}

// A client tool's flags come from its command line only, and its help says so.
TEST(FlagsTest, AFlagSetThatIgnoresTheEnvironmentNamesNoVariable) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  flags.IgnoreEnvironment();
  ASSERT_TRUE(flags.Parse({"--verbose"}, FakeEnv({{"LOSAE_PORT", "9"}})).ok());
  EXPECT_EQ(s.port, 50054);
  EXPECT_TRUE(s.verbose);
  const std::string help = flags.Help();
  EXPECT_THAT(help, HasSubstr("--port  (default 50054)"));
  EXPECT_THAT(help, Not(HasSubstr("LOSAE_")));
}

// A client tool reads its own variables (LOSAE_CLI_PORT), not a server's that share the
// environment, names them in its help, and its command line still beats them.
TEST(FlagsTest, AnotherEnvironmentPrefixReadsOnlyItsOwnVariables) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  flags.SetEnvironmentPrefix("LOSAE_CLI_");
  ASSERT_TRUE(flags
                  .Parse(std::vector<std::string>{},
                         FakeEnv({{"LOSAE_PORT", "9"}, {"LOSAE_CLI_TIMEOUT", "5s"}}))
                  .ok());
  EXPECT_EQ(s.port, 50054);
  EXPECT_EQ(s.timeout, absl::Seconds(5));
  EXPECT_THAT(flags.Help(), HasSubstr("--port  (env LOSAE_CLI_PORT, default 50054)"));

  Settings again;
  FlagSet flags_again = MakeFlags(again);
  flags_again.SetEnvironmentPrefix("LOSAE_CLI_");
  ASSERT_TRUE(flags_again.Parse({"--port=7"}, FakeEnv({{"LOSAE_CLI_PORT", "8"}})).ok());
  EXPECT_EQ(again.port, 7);
  absl::StatusOr<std::vector<std::string>> bad =
      flags_again.Parse(std::vector<std::string>{}, FakeEnv({{"LOSAE_CLI_PORT", "eight"}}));
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("[LOSAE_CLI_PORT]"));
}

TEST(FlagsTest, DoubleDashEndsFlags) {
  Settings s;
  FlagSet flags = MakeFlags(s);
  auto positional = flags.Parse({"--port=1", "--", "--port=2"}, FakeEnv({}));
  ASSERT_TRUE(positional.ok());
  EXPECT_THAT(*positional, ElementsAre("--port=2"));
  EXPECT_EQ(s.port, 1);
}

TEST(FlagsTest, EnvVarNames) {
  EXPECT_EQ(EnvVarName("metrics_port"), "LOSAE_METRICS_PORT");
  EXPECT_EQ(EnvVarName("llm-base-url"), "LOSAE_LLM_BASE_URL");
  EXPECT_EQ(EnvVarName("token_file", "LOSAE_CLI_"), "LOSAE_CLI_TOKEN_FILE");
}

}  // namespace
}  // namespace losae::config
