// losae plan --world FILE --scores FILE.json --start ID [--objective] [--solver] [--addr] [--json]
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "common/config/flags.h"
#include "common/mapviz/map_picture.h"
#include "common/runtime/channel.h"
#include "common/runtime/grpc_status.h"
#include "common/world/world.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "losae/v1/planning.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "services/planning/service/planning_service.h"
#include "tools/losae/command.h"

namespace losae::cli {
namespace {

using Json = nlohmann::json;

// The scores file: {"hammer": 0.3, ...} or {"scores": {...} | [{"label", "probability"}, ...],
// "rooms": {"tool storage": 0.6, ...}, "similarity": {"hammer": 0.8, ...}}.
struct ScoresFile {
  std::map<std::string, double> labels;
  std::map<std::string, double> rooms;
  std::map<std::string, double> similarity;
};

absl::Status ReadNumberMap(const Json& value, const std::string& where,
                           std::map<std::string, double>* out) {
  if (value.is_object()) {
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (!it->is_number()) {
        return absl::InvalidArgumentError(absl::StrCat(where, ".", it.key(), ": not a number"));
      }
      (*out)[it.key()] = it->get<double>();
    }
    return absl::OkStatus();
  }
  if (value.is_array()) {
    for (size_t i = 0; i < value.size(); ++i) {
      const Json& entry = value[i];
      if (!entry.is_object() || !entry.contains("label") || !entry["label"].is_string() ||
          !entry.contains("probability") || !entry["probability"].is_number()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, "[", i, "]: expected {\"label\": ..., \"probability\": ...}"));
      }
      (*out)[entry["label"].get<std::string>()] = entry["probability"].get<double>();
    }
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(absl::StrCat(where, ": expected an object or an array"));
}

absl::StatusOr<ScoresFile> LoadScores(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open scores file ", path));
  Json root = Json::parse(in, nullptr, false);
  if (root.is_discarded() || !root.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a JSON object"));
  }
  ScoresFile scores;
  absl::Status status;
  if (root.contains("scores")) {
    status = ReadNumberMap(root["scores"], "scores", &scores.labels);
    if (status.ok() && root.contains("rooms")) {
      status = ReadNumberMap(root["rooms"], "rooms", &scores.rooms);
    }
    if (status.ok() && root.contains("similarity")) {
      status = ReadNumberMap(root["similarity"], "similarity", &scores.similarity);
    }
  } else {
    status = ReadNumberMap(root, "scores", &scores.labels);
  }
  if (!status.ok()) return absl::InvalidArgumentError(absl::StrCat(path, ": ", status.message()));
  return scores;
}

// A label's probability is shared equally by its instances; a waypoint's similarity is the best
// similarity among the labels seen there.
v1::PlanSearchRequest BuildRequest(const world::World& world, const ScoresFile& scores,
                                   const std::string& start) {
  v1::PlanSearchRequest request;
  *request.mutable_graph() = mapviz::MapOfWorld(world);
  std::map<std::string, int> instances;
  for (const world::Object& o : world.objects) ++instances[o.label];
  std::map<std::string, double> similarity;
  for (const world::Object& o : world.objects) {
    auto p = scores.labels.find(o.label);
    v1::ScoredObject* out = request.add_objects();
    out->set_label(o.label);
    out->set_waypoint_id(o.waypoint);
    out->set_probability(p == scores.labels.end() ? 0.0 : p->second / instances[o.label]);
    auto s = scores.similarity.find(o.label);
    if (s != scores.similarity.end()) {
      auto [it, inserted] = similarity.emplace(o.waypoint, s->second);
      if (!inserted) it->second = std::max(it->second, s->second);
    }
  }
  for (const auto& [waypoint, value] : similarity) {
    v1::WaypointSimilarity* out = request.add_similarity();
    out->set_waypoint_id(waypoint);
    out->set_similarity(value);
  }
  for (const auto& [room, p] : scores.rooms) {
    v1::RoomProbability* out = request.add_rooms();
    out->set_name(room);
    out->set_probability(p);
  }
  request.set_start_waypoint_id(start);
  return request;
}

absl::StatusOr<v1::PlanSearchResponse> PlanInProcess(const v1::PlanSearchRequest& request) {
  planning::Planner planner;
  absl::StatusOr<planning::PlanningInput> input = planning::FromProto(request, planner.config());
  if (!input.ok()) return input.status();
  absl::StatusOr<planning::Plan> plan = planner.PlanSearch(input->graph, input->query);
  if (!plan.ok()) return plan.status();
  v1::PlanSearchResponse response;
  planning::ToProto(*plan, &response);
  return response;
}

absl::StatusOr<v1::PlanSearchResponse> PlanRemote(const runtime::ChannelOptions& server,
                                                  const v1::PlanSearchRequest& request,
                                                  absl::Duration timeout) {
  const std::string& addr = server.address;
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = runtime::MakeChannel(server);
  if (!channel.ok()) return channel.status();
  auto stub = v1::PlanningService::NewStub(*channel);
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + timeout));
  v1::PlanSearchResponse response;
  grpc::Status status = stub->PlanSearch(&context, request, &response);
  if (!status.ok()) return runtime::FromGrpcStatus(status, absl::StrCat("PlanSearch at ", addr));
  return response;
}

void PrintTable(const v1::PlanSearchResponse& plan) {
  std::printf(
      "plan: objective %s, solver %s%s, %d stops, eq.3 cost %.3f, expected distance %.2f m, "
      "expected time %.0f s, %.2f ms\n",
      plan.objective().c_str(), plan.solver_used().c_str(), plan.optimal() ? " (optimal)" : "",
      plan.stops_size(), plan.cost(), plan.expected_distance(), plan.expected_seconds(),
      plan.solve_seconds() * 1000);
  std::printf("  %3s  %-10s %7s %7s %8s %8s  %s\n", "#", "waypoint", "score", "cum.p", "leg m",
              "total m", "labels  [route]");
  for (int i = 0; i < plan.stops_size(); ++i) {
    const v1::PlannedStop& stop = plan.stops(i);
    std::printf("  %3d  %-10s %7.3f %7.3f %8.2f %8.2f  %s  [%s]%s\n", i + 1,
                stop.waypoint_id().c_str(), stop.score(), stop.cumulative_probability(),
                stop.leg_distance(), stop.cumulative_distance(),
                absl::StrJoin(stop.labels(), ", ").c_str(),
                absl::StrJoin(stop.route(), " > ").c_str(),
                i == plan.give_up_index() ? "  <- give up after this stop" : "");
  }
  if (plan.unreachable_waypoint_ids_size() > 0) {
    std::printf("unreachable from the start (left out): %s\n",
                absl::StrJoin(plan.unreachable_waypoint_ids(), ", ").c_str());
  }
}

}  // namespace

int RunPlanCommand(const CommandArgs& args) {
  std::string world_path, scores_path, start;
  runtime::ChannelOptions server;
  std::string& addr = server.address;
  std::string objective = planning::kDefaultObjective, solver = "auto";
  bool as_json = false;
  bool uniform = false;
  absl::Duration timeout = absl::Seconds(30);
  config::FlagSet flags("losae plan",
                        "Plan a search route over a world's seen objects for given label scores.");
  flags.AddString("world", &world_path, "world file");
  flags.AddString("scores", &scores_path,
                  "JSON: {label: probability} or {\"scores\": ..., \"rooms\": ..., "
                  "\"similarity\": ...}");
  flags.AddString("start", &start, "start waypoint id");
  flags.AddString("objective", &objective,
                  absl::StrCat(absl::StrJoin(planning::ObjectiveNames(), " | "), " (default ",
                               planning::kDefaultObjective, ": the least expected time to find)"));
  flags.AddString("solver", &solver, "auto | exact | heuristic | permutation");
  flags.AddString("addr", &addr, "losae-planning HOST:PORT (empty = plan in this process)");
  runtime::AddChannelFlags(flags, "", &server, /*with_token=*/true);
  flags.AddDuration("timeout", &timeout, "deadline of the remote call");
  flags.AddBool("json", &as_json, "print the PlanSearchResponse as JSON");
  flags.AddBool("uniform", &uniform,
                "no scores file: every seen label equally likely (pure distance planning)");
  bool help = false;
  absl::StatusOr<std::vector<std::string>> positional =
      ParseCommandFlags(flags, args, CommandEnvPrefix("plan"), &help);
  if (help) return 0;
  if (!positional.ok() || !positional->empty() || world_path.empty() ||
      (scores_path.empty() == !uniform) || start.empty()) {
    std::fprintf(stderr,
                 "losae plan: %s\nusage: losae plan --world FILE --scores FILE.json "
                 "--start ID [--objective O] [--solver S] [--addr HOST:PORT] [--json]\n",
                 positional.ok() ? "--world, --start and one of --scores or --uniform are required"
                                 : std::string(positional.status().message()).c_str());
    return 2;
  }
  absl::StatusOr<world::World> world = world::LoadWorldFile(world_path);
  if (!world.ok()) {
    std::fprintf(stderr, "losae plan: %s\n", std::string(world.status().message()).c_str());
    return 1;
  }
  absl::StatusOr<ScoresFile> scores = ScoresFile{};
  if (uniform) {
    for (const world::Object& o : world->objects) scores->labels[o.label] = 1.0;
  } else {
    scores = LoadScores(scores_path);
  }
  if (!scores.ok()) {
    std::fprintf(stderr, "losae plan: %s\n", std::string(scores.status().message()).c_str());
    return 1;
  }
  v1::PlanSearchRequest request = BuildRequest(*world, *scores, start);
  request.set_objective(objective);
  request.set_solver(solver);
  absl::StatusOr<v1::PlanSearchResponse> plan =
      addr.empty() ? PlanInProcess(request) : PlanRemote(server, request, timeout);
  if (!plan.ok()) {
    std::fprintf(stderr, "losae plan: %s\n", std::string(plan.status().message()).c_str());
    return 1;
  }
  if (as_json) {
    std::string json;
    google::protobuf::util::JsonPrintOptions options;
    options.add_whitespace = true;
    options.preserve_proto_field_names = true;
    options.always_print_primitive_fields = true;
    (void)google::protobuf::util::MessageToJsonString(*plan, &json, options);
    std::fputs(json.c_str(), stdout);
    return 0;
  }
  PrintTable(*plan);
  return 0;
}

}  // namespace losae::cli
