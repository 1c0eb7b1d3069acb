#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "tools/losae/command.h"

namespace {

struct Group {
  const char* name;
  const char* summary;
  std::function<int(const losae::cli::CommandArgs&)> run;
};

const std::vector<Group>& Groups() {
  static const auto* groups = new std::vector<Group>{
      {"world", "check FILE [--json]   validate a world file and print its figures",
       losae::cli::RunWorldCommand},
      {"plan", "--world F --scores F --start ID   plan a search route (table or --json)",
       losae::cli::RunPlanCommand},
      {"score", "--target T --seen \"a,b\" | --world F --trials   p(target | seen) as a table",
       losae::cli::RunScoreCommand},
      {"robot", "status | navigate WAYPOINT | capture --out DIR   check a robot or the simulator",
       losae::cli::RunRobotCommand},
      {"explore", "[ID --watch | ID --cancel]   map every waypoint's objects; re-attach, stop",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("explore", a);
       }},
      {"find", "TARGET [--method M --replan --no_grasp --json]   run a search episode, live",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("find", a);
       }},
      {"episodes", "   the latest episodes",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("episodes", a);
       }},
      {"episode", "ID [--watch] [--plot F --world W]   one episode, its picture",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("episode", a);
       }},
      {"objects", "[--label L --waypoint W]   the object memory",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("objects", a);
       }},
      {"forget", "ID... | --all   remove objects from the memory",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("forget", a);
       }},
      {"cancel", "ID   stop a running episode",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("cancel", a);
       }},
      {"robots", "[--addr FLEET]   a fleet's robots (losae-fleet): answering, where, doing what",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("robots", a);
       }},
      {"resolve", "TEXT [--json]   which detector label a text means, and the nearest",
       [](const losae::cli::CommandArgs& a) {
         return losae::cli::RunOrchestratorCommand("resolve", a);
       }},
      {"sim", "place --world F --trial N | truth | speed S   stage a trial, pace the sim",
       losae::cli::RunSimCommand},
      {"detect", "IMAGE [--depth D --camera F] [--out F]   detect and locate objects in an image",
       losae::cli::RunDetectCommand},
  };
  return *groups;
}

void PrintUsage(std::FILE* out) {
  std::fputs("usage: losae <command> [args]\n\ncommands:\n", out);
  for (const Group& group : Groups()) std::fprintf(out, "  %s %s\n", group.name, group.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    PrintUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  for (const Group& group : Groups()) {
    if (std::strcmp(argv[1], group.name) == 0) {
      return group.run(losae::cli::CommandArgs(argv + 2, argv + argc));
    }
  }
  std::fprintf(stderr, "losae: unknown command \"%s\"\n", argv[1]);
  PrintUsage(stderr);
  return 2;
}
