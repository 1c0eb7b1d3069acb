#include "common/logging/log.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace losae::log {
namespace {

using ::testing::HasSubstr;

class LogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SetServiceName("planning");
    SetMinLevel(Level::kInfo);
    SetSinkForTesting(&sink_);
  }
  void TearDown() override { SetSinkForTesting(nullptr); }
  std::string sink_;
};

TEST_F(LogTest, WritesOneJsonObjectPerLine) {
  Info("plan ready", {{"stops", 4}, {"cost", -1.25}, {"optimal", true}, {"solver", "exact"}});
  ASSERT_FALSE(sink_.empty());
  EXPECT_EQ(sink_.back(), '\n');
  EXPECT_EQ(sink_.find('\n'), sink_.size() - 1);
  nlohmann::json line = nlohmann::json::parse(sink_);
  EXPECT_EQ(line["level"], "info");
  EXPECT_EQ(line["service"], "planning");
  EXPECT_EQ(line["msg"], "plan ready");
  EXPECT_EQ(line["stops"], 4);
  EXPECT_DOUBLE_EQ(line["cost"].get<double>(), -1.25);
  EXPECT_EQ(line["optimal"], true);
  EXPECT_EQ(line["solver"], "exact");
  EXPECT_THAT(line["ts"].get<std::string>(), ::testing::MatchesRegex(
                                                 "[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:.]+Z"));
}

TEST_F(LogTest, EscapesQuotesNewlinesAndInvalidUtf8) {
  Warning("odd \"label\"\nsecond line", {{"label", std::string("bad\xff utf8")}});
  nlohmann::json line = nlohmann::json::parse(sink_);
  EXPECT_EQ(line["msg"], "odd \"label\"\nsecond line");
  EXPECT_THAT(line["label"].get<std::string>(), HasSubstr("utf8"));
}

TEST_F(LogTest, NonFiniteNumbersStayValidJson) {
  Info("distance", {{"value", 1.0 / 0.0}});
  nlohmann::json line = nlohmann::json::parse(sink_);
  EXPECT_EQ(line["value"], "inf");
}

TEST_F(LogTest, BelowMinimumLevelIsDropped) {
  Debug("noise");
  EXPECT_TRUE(sink_.empty());
  SetMinLevel(Level::kDebug);
  Debug("detail");
  EXPECT_THAT(sink_, HasSubstr("\"level\":\"debug\""));
}

TEST_F(LogTest, StatusFieldsCarryCodeAndMessage) {
  Error("failed", {{"error", absl::InvalidArgumentError("bad start")}});
  nlohmann::json line = nlohmann::json::parse(sink_);
  EXPECT_THAT(line["error"].get<std::string>(), HasSubstr("INVALID_ARGUMENT: bad start"));
}

TEST(LogLevelTest, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(*ParseLevel("DEBUG"), Level::kDebug);
  EXPECT_EQ(*ParseLevel("warn"), Level::kWarning);
  EXPECT_EQ(ParseLevel("loud").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace losae::log
