#include <cstdio>
#include <string>

#include "common/config/flags.h"
#include "common/world/world.h"
#include "nlohmann/json.hpp"
#include "tools/losae/command.h"

namespace losae::cli {
namespace {

int WorldCheck(const CommandArgs& args) {
  bool as_json = false;
  config::FlagSet flags("losae world check FILE", "Validate a world file and print its figures.");
  flags.AddBool("json", &as_json, "print the figures as one JSON object");
  bool help = false;
  absl::StatusOr<std::vector<std::string>> positional =
      ParseCommandFlags(flags, args, CommandEnvPrefix("world"), &help);
  if (help) return 0;
  if (!positional.ok()) {
    std::fprintf(stderr, "losae world check: %s\n",
                 std::string(positional.status().message()).c_str());
    return 2;
  }
  if (positional->size() != 1) {
    std::fputs("usage: losae world check FILE [--json]\n", stderr);
    return 2;
  }
  const std::string& path = positional->front();
  absl::StatusOr<world::World> loaded = world::LoadWorldFile(path);
  if (!loaded.ok()) {
    if (as_json) {
      nlohmann::json error = {
          {"file", path}, {"valid", false}, {"error", std::string(loaded.status().message())}};
      std::puts(error.dump(2).c_str());
    }
    std::fprintf(stderr, "losae world check: %s\n", std::string(loaded.status().message()).c_str());
    return 1;
  }
  absl::StatusOr<world::WorldSummary> summary = world::SummarizeWorld(*loaded);
  if (!summary.ok()) {
    std::fprintf(stderr, "losae world check: %s\n",
                 std::string(summary.status().message()).c_str());
    return 1;
  }
  if (as_json) {
    nlohmann::json out = {{"file", path},
                          {"valid", true},
                          {"name", summary->name},
                          {"waypoints", summary->waypoints},
                          {"edges", summary->edges},
                          {"objects", summary->objects},
                          {"waypoints_with_objects", summary->waypoints_with_objects},
                          {"distinct_labels", summary->distinct_labels},
                          {"rooms", summary->rooms},
                          {"trials", summary->trials},
                          {"geodesic_diameter_m", summary->geodesic_diameter},
                          {"connected_components", summary->connected_components}};
    std::puts(out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: valid world \"%s\"\n", path.c_str(), summary->name.c_str());
  auto row = [](const char* name, int value) { std::printf("  %-24s %6d\n", name, value); };
  row("waypoints", summary->waypoints);
  row("edges", summary->edges);
  row("objects", summary->objects);
  row("waypoints with objects", summary->waypoints_with_objects);
  row("distinct labels", summary->distinct_labels);
  row("rooms", summary->rooms);
  row("trials", summary->trials);
  std::printf("  %-24s %8.2f m\n", "geodesic diameter", summary->geodesic_diameter);
  row("connected components", summary->connected_components);
  return 0;
}

}  // namespace

int RunWorldCommand(const CommandArgs& args) {
  if (args.empty() || args.front() == "--help" || args.front() == "-h") {
    std::fputs("usage: losae world check FILE [--json]\n", args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  if (args.front() == "check") return WorldCheck(CommandArgs(args.begin() + 1, args.end()));
  std::fprintf(stderr, "losae world: unknown subcommand \"%s\" (expected check)\n",
               args.front().c_str());
  return 2;
}

}  // namespace losae::cli
