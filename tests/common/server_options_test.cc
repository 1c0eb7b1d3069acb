#include "common/runtime/server_options.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::runtime {
namespace {

using ::testing::HasSubstr;

TEST(ServerOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(DefaultServerOptions("planning", 50054, 9104).Validate().ok());
}

TEST(ServerOptionsTest, ValidateNamesTheBadSetting) {
  ServerOptions options = DefaultServerOptions("planning", 50054, 9104);
  options.port = 70000;
  EXPECT_THAT(std::string(options.Validate().message()), HasSubstr("--port 70000"));
  options = DefaultServerOptions("planning", 50054, -2);
  EXPECT_THAT(std::string(options.Validate().message()), HasSubstr("--metrics_port"));
  options = DefaultServerOptions("planning", 1, 1);
  options.log_level = "chatty";
  EXPECT_THAT(std::string(options.Validate().message()), HasSubstr("unknown log level"));
  options = DefaultServerOptions("", 1, 1);
  EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ServerOptionsTest, FlagsBindToTheStruct) {
  ServerOptions options = DefaultServerOptions("planning", 50054, 9104);
  config::FlagSet flags("x", "y");
  AddServerFlags(flags, &options);
  auto parsed = flags.Parse({"--bind=0.0.0.0", "--metrics_port=-1", "--shutdown_grace=3s"},
                            [](const std::string& name) -> std::optional<std::string> {
                              if (name == "LOSAE_PORT") return "6000";
                              return std::nullopt;
                            });
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(options.port, 6000);
  EXPECT_EQ(options.bind, "0.0.0.0");
  EXPECT_EQ(options.metrics_port, -1);
  EXPECT_EQ(options.shutdown_grace, absl::Seconds(3));
}

}  // namespace
}  // namespace losae::runtime
