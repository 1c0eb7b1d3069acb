// The losae CLI and the health probe as an operator runs them.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/testing/subprocess.h"

namespace losae {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

const std::string kCampus = std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json";

TEST(WorldCheckTest, PrintsTheFiguresOfAValidWorld) {
  testing::CommandResult result = testing::RunCommand({LOSAE_CLI, "world", "check", kCampus});
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("valid world \"campus-farm\""));
  EXPECT_THAT(result.output, MatchesRegex("(.|\n)*waypoints +30\n(.|\n)*"));
  EXPECT_THAT(result.output, MatchesRegex("(.|\n)*trials +15\n(.|\n)*"));
  EXPECT_THAT(result.output, HasSubstr("geodesic diameter"));
}

// The README's way to a bare `losae`: `cmake --install build --component losae --prefix P`
// puts it in P/bin, and it runs from there.
TEST(InstallTest, TheCliInstallsIntoThePrefixsBin) {
  const std::string prefix = ::testing::TempDir() + "/losae-install-" + std::to_string(getpid());
  testing::CommandResult installed =
      testing::RunCommand({LOSAE_CMAKE, "--install", LOSAE_BINARY_DIR, "--component", "losae",
                           "--prefix", prefix, "--strip"},
                          absl::Seconds(120));
  ASSERT_EQ(installed.exit_code, 0) << installed.output;
  testing::CommandResult run =
      testing::RunCommand({prefix + "/bin/losae", "world", "check", kCampus});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("valid world \"campus-farm\""));
  std::filesystem::remove_all(prefix);
}

TEST(WorldCheckTest, JsonOutputHasEveryCount) {
  testing::CommandResult result =
      testing::RunCommand({LOSAE_CLI, "world", "check", kCampus, "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  nlohmann::json out = nlohmann::json::parse(result.output);
  EXPECT_EQ(out["valid"], true);
  EXPECT_EQ(out["waypoints"], 30);
  EXPECT_EQ(out["trials"], 15);
  EXPECT_EQ(out["rooms"], 5);
  for (const char* key : {"edges", "objects", "waypoints_with_objects", "geodesic_diameter_m"}) {
    EXPECT_TRUE(out.contains(key)) << key;
  }
  EXPECT_GT(out["geodesic_diameter_m"].get<double>(), 10.0);
}

TEST(WorldCheckTest, AnEdgeToAnUnknownWaypointFailsNamingTheEdge) {
  nlohmann::json world = nlohmann::json::parse(std::ifstream(kCampus));
  world["edges"].push_back({{"from", "ts1"}, {"to", "w99"}});
  const size_t index = world["edges"].size() - 1;
  const std::string path = absl::StrCat(::testing::TempDir(), "/bad_world.json");
  std::ofstream(path) << world.dump(2);

  testing::CommandResult result = testing::RunCommand({LOSAE_CLI, "world", "check", path});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output,
              HasSubstr(absl::StrCat("edges[", index, "] (ts1 - w99): unknown waypoint \"w99\"")));
}

TEST(WorldCheckTest, UsageErrorsExitTwo) {
  EXPECT_EQ(testing::RunCommand({LOSAE_CLI, "world", "check"}).exit_code, 2);
  EXPECT_EQ(testing::RunCommand({LOSAE_CLI, "world", "frobnicate"}).exit_code, 2);
  EXPECT_EQ(testing::RunCommand({LOSAE_CLI, "nope"}).exit_code, 2);
  EXPECT_EQ(testing::RunCommand({LOSAE_CLI, "world", "check", "/missing.json"}).exit_code, 1);
}

TEST(PlanCommandTest, PlansInProcessAndOverGrpcAlike) {
  const std::string scores = absl::StrCat(::testing::TempDir(), "/scores.json");
  std::ofstream(scores) << R"({"scores": {"hammer": 0.5, "tool table": 0.3, "water tap": 0.2}})";
  testing::CommandResult local = testing::RunCommand(
      {LOSAE_CLI, "plan", "--world", kCampus, "--scores", scores, "--start", "hs4", "--json"});
  ASSERT_EQ(local.exit_code, 0) << local.output;
  nlohmann::json plan = nlohmann::json::parse(local.output);
  ASSERT_EQ(plan["stops"].size(), 2u);            // ts2 (hammer, tool table) and ws1 (water tap)
  EXPECT_EQ(plan["objective"], "expected_time");  // the default
  EXPECT_EQ(plan["optimal"], true);

  absl::StatusOr<testing::RunningService> planning = testing::StartService(LOSAE_PLANNING);
  ASSERT_TRUE(planning.ok()) << planning.status();
  testing::CommandResult remote =
      testing::RunCommand({LOSAE_CLI, "plan", "--world", kCampus, "--scores", scores, "--start",
                           "hs4", "--json", "--addr", planning->address()});
  ASSERT_EQ(remote.exit_code, 0) << remote.output;
  nlohmann::json remote_plan = nlohmann::json::parse(remote.output);
  EXPECT_EQ(remote_plan["stops"], plan["stops"]);
  EXPECT_EQ(remote_plan["cost"], plan["cost"]);

  // The same from the plan command's own variable; a server's LOSAE_ADDR, or the orchestrator
  // commands' LOSAE_CLI_ADDR, in the environment is not its.
  testing::CommandResult from_environment = testing::RunCommand(
      {"/usr/bin/env", "LOSAE_CLI_PLAN_ADDR=" + planning->address(), "LOSAE_ADDR=127.0.0.1:1",
       "LOSAE_CLI_ADDR=127.0.0.1:1", LOSAE_CLI, "plan", "--world", kCampus, "--scores", scores,
       "--start", "hs4", "--json"});
  ASSERT_EQ(from_environment.exit_code, 0) << from_environment.output;
  EXPECT_EQ(nlohmann::json::parse(from_environment.output)["stops"], plan["stops"]);

  testing::CommandResult table = testing::RunCommand(
      {LOSAE_CLI, "plan", "--world", kCampus, "--scores", scores, "--start", "hs4"});
  EXPECT_EQ(table.exit_code, 0);
  EXPECT_THAT(table.output, HasSubstr("give up after this stop"));
  EXPECT_THAT(table.output, HasSubstr("hammer, tool table"));
}

TEST(PlanCommandTest, ErrorsAreReported) {
  testing::CommandResult bad_start = testing::RunCommand(
      {LOSAE_CLI, "plan", "--world", kCampus, "--uniform", "--start", "nowhere"});
  EXPECT_EQ(bad_start.exit_code, 1);
  EXPECT_THAT(bad_start.output, HasSubstr("start_waypoint_id \"nowhere\": unknown waypoint"));
  testing::CommandResult no_scores =
      testing::RunCommand({LOSAE_CLI, "plan", "--world", kCampus, "--start", "hs4"});
  EXPECT_EQ(no_scores.exit_code, 2);
  testing::CommandResult down =
      testing::RunCommand({LOSAE_CLI, "plan", "--world", kCampus, "--uniform", "--start", "hs4",
                           "--addr", "127.0.0.1:1", "--timeout", "500ms"});
  EXPECT_EQ(down.exit_code, 1);
  EXPECT_THAT(down.output, HasSubstr("PlanSearch at 127.0.0.1:1"));
  testing::CommandResult down_by_environment = testing::RunCommand(
      {"/usr/bin/env", "LOSAE_CLI_PLAN_ADDR=127.0.0.1:1", "LOSAE_CLI_PLAN_TIMEOUT=500ms", LOSAE_CLI,
       "plan", "--world", kCampus, "--uniform", "--start", "hs4"});
  EXPECT_EQ(down_by_environment.exit_code, 1);
  EXPECT_THAT(down_by_environment.output, HasSubstr("PlanSearch at 127.0.0.1:1"));
  testing::CommandResult bad_variable =
      testing::RunCommand({"/usr/bin/env", "LOSAE_CLI_PLAN_TIMEOUT=soon", LOSAE_CLI, "plan",
                           "--world", kCampus, "--uniform", "--start", "hs4"});
  EXPECT_EQ(bad_variable.exit_code, 2);
  EXPECT_THAT(bad_variable.output, HasSubstr("[LOSAE_CLI_PLAN_TIMEOUT]"));
  testing::CommandResult help = testing::RunCommand({LOSAE_CLI, "plan", "--help"});
  EXPECT_THAT(help.output, HasSubstr("--addr  (env LOSAE_CLI_PLAN_ADDR, default"));
  testing::CommandResult orchestrator_help = testing::RunCommand({LOSAE_CLI, "objects", "--help"});
  EXPECT_THAT(orchestrator_help.output,
              HasSubstr("--token_file  (env LOSAE_CLI_TOKEN_FILE, default"));
}

TEST(ScoreCommandTest, PrintsASortedDistributionOffline) {
  testing::CommandResult result = testing::RunCommand(
      {LOSAE_CLI, "score", "--target", "sprinkler", "--seen", "garden hose, chisel,paint can"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("p(sprinkler | seen object), backend offline"));
  // Sorted: the garden hose comes first.
  EXPECT_LT(result.output.find("garden hose"), result.output.find("chisel"));
  testing::CommandResult json = testing::RunCommand(
      {LOSAE_CLI, "score", "--target", "sprinkler", "--seen", "garden hose,chisel", "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.output;
  nlohmann::json parsed = nlohmann::json::parse(json.output);
  EXPECT_NEAR(
      parsed["scores"]["garden hose"].get<double>() + parsed["scores"]["chisel"].get<double>(), 1.0,
      1e-9);
}

TEST(ScoreCommandTest, RanksTheTrialsOfAWorld) {
  testing::CommandResult result =
      testing::RunCommand({LOSAE_CLI, "score", "--world", kCampus, "--trials", "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  nlohmann::json parsed = nlohmann::json::parse(result.output);
  EXPECT_EQ(parsed["count"], 15);
  EXPECT_EQ(parsed["trials"].size(), 15u);
  EXPECT_EQ(parsed["trials"][0]["next_to"], "hammer");  // nails were placed by the hammer
  EXPECT_GE(parsed["top3"].get<int>(), parsed["top1"].get<int>());
}

TEST(ScoreCommandTest, BadLabelsAreRejected) {
  testing::CommandResult result =
      testing::RunCommand({LOSAE_CLI, "score", "--target", "", "--seen", "hammer"});
  EXPECT_NE(result.exit_code, 0);
  testing::CommandResult control =
      testing::RunCommand({LOSAE_CLI, "score", "--target", "dr\x01ill", "--seen", "hammer"});
  EXPECT_EQ(control.exit_code, 1);
  EXPECT_THAT(control.output, HasSubstr("control character"));
}

TEST(RobotCommandTest, StatusNavigateAndCaptureAgainstTheSimulator) {
  absl::StatusOr<testing::RunningService> sim = testing::StartService(
      LOSAE_SPOT_SIM,
      {"--world=" + kCampus, "--start=hs4", "--username=op", "--password=pw", "--sim_control"});
  ASSERT_TRUE(sim.ok()) << sim.status();
  const std::string password_file = absl::StrCat(::testing::TempDir(), "/robot_password");
  std::ofstream(password_file) << "pw\n";
  auto robot = [&](std::vector<std::string> args) {
    std::vector<std::string> argv = {LOSAE_CLI, "robot"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--addr", sim->address(), "--robot_username", "op",
                             "--robot_password_file", password_file});
    return testing::RunCommand(argv);
  };
  testing::CommandResult status = robot({"status"});
  ASSERT_EQ(status.exit_code, 0) << status.output;
  EXPECT_THAT(status.output, HasSubstr("waypoint    hs4"));
  testing::CommandResult navigate = robot({"navigate", "ts2"});
  ASSERT_EQ(navigate.exit_code, 0) << navigate.output;
  EXPECT_THAT(navigate.output, HasSubstr("reached ts2"));
  const std::string out = ::testing::TempDir();
  testing::CommandResult capture = robot({"capture", "--out", out});
  ASSERT_EQ(capture.exit_code, 0) << capture.output;
  EXPECT_TRUE(std::ifstream(out + "/color.png").good());
  nlohmann::json camera = nlohmann::json::parse(std::ifstream(out + "/camera.json"));
  EXPECT_EQ(camera["width"], 640);
  // What the robot saw, through `losae detect` with the world as the label map: from ts2 the
  // watering can at ts1, (1.5, 26.3), about 4.5 m away.
  testing::CommandResult detect = testing::RunCommand(
      {LOSAE_CLI, "detect", out + "/color.png", "--depth", out + "/depth_mm.png", "--camera",
       out + "/camera.json", "--label_map", kCampus, "--out", out + "/annotated.png"});
  ASSERT_EQ(detect.exit_code, 0) << detect.output;
  EXPECT_THAT(detect.output, HasSubstr("watering can"));
  EXPECT_THAT(detect.output, HasSubstr("1.5"));
  EXPECT_THAT(detect.output, HasSubstr("26.3"));
  EXPECT_THAT(detect.output, HasSubstr("by aruco"));
  EXPECT_TRUE(std::ifstream(out + "/annotated.png").good());
  testing::CommandResult no_image = testing::RunCommand({LOSAE_CLI, "detect"});
  EXPECT_EQ(no_image.exit_code, 2);
  testing::CommandResult missing =
      testing::RunCommand({LOSAE_CLI, "detect", out + "/nothing.png", "--label_map", kCampus});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("cannot open"));
  testing::CommandResult unknown = robot({"navigate", "nowhere"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.output, HasSubstr("STATUS_UNKNOWN_WAYPOINT"));
  testing::CommandResult wrong = testing::RunCommand(
      {LOSAE_CLI, "robot", "status", "--addr", sim->address(), "--robot_username", "op"});
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_THAT(wrong.output, HasSubstr("authentication failed"));
}

TEST(HealthProbeTest, FailsWhenNothingListens) {
  testing::CommandResult result =
      testing::RunCommand({LOSAE_HEALTH_PROBE, "--addr", "127.0.0.1:1", "--timeout", "300ms"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(testing::RunCommand({LOSAE_HEALTH_PROBE}).exit_code, 2);
}

}  // namespace
}  // namespace losae
