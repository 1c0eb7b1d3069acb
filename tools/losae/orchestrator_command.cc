// losae explore | find TARGET | episodes | episode ID [--plot F] | objects | forget | cancel ID,
// against losae-orchestrator; and losae sim place|truth against losae-spot-sim.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "common/config/flags.h"
#include "common/runtime/channel.h"
#include "common/runtime/grpc_status.h"
#include "common/world/world.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/time_util.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "losae/v1/fleet.grpc.pb.h"
#include "losae/v1/orchestrator.grpc.pb.h"
#include "losae/v1/sim_control.grpc.pb.h"
#include "tools/losae/command.h"
#include "tools/losae/episode_plot.h"
#include "tools/losae/live_line.h"
#include "tools/sim_requests/place_target.h"

namespace losae::cli {
namespace {

using google::protobuf::util::TimeUtil;

int Fail(const std::string& what, const absl::Status& status) {
  // The code too: scripts tell "retry later" (RESOURCE_EXHAUSTED) from "fix your token".
  std::fprintf(stderr, "losae %s: %s (%s)\n", what.c_str(), std::string(status.message()).c_str(),
               absl::StatusCodeToString(status.code()).c_str());
  // And the server's error details: what a program acts on, a person can too.
  if (const std::string details = runtime::DetailsText(status); !details.empty())
    std::fprintf(stderr, "  details: %s\n", details.c_str());
  std::map<std::string, std::string> facts;
  if (runtime::ErrorReason(status, &facts) == "EPISODE_RUNNING" && facts.count("episode_id"))
    std::fprintf(stderr, "  watch it: losae episode %s --watch\n", facts["episode_id"].c_str());
  return 1;
}

std::string Json(const google::protobuf::Message& message) {
  std::string text;
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(message, &text, options);
  return text;
}

std::string StateName(v1::EpisodeState state) {
  std::string name = v1::EpisodeState_Name(state);
  return name.substr(std::string("EPISODE_STATE_").size());
}

using ChannelPtr = std::shared_ptr<grpc::Channel>;

std::unique_ptr<v1::SearchOrchestrator::Stub> Orchestrator(const ChannelPtr& channel) {
  return v1::SearchOrchestrator::NewStub(channel);
}

void PrintSummary(const v1::Episode& e) {
  std::printf("episode     %s\n", e.id().c_str());
  std::printf(
      "target      %s%s (method %s%s)\n", e.request().target_label().c_str(),
      e.asked_target().empty() ? "" : absl::StrCat(" (asked: \"", e.asked_target(), "\")").c_str(),
      e.request().method().c_str(), e.request().replan() ? ", replan" : "");
  std::printf("outcome     %s%s%s\n", StateName(e.state()).c_str(),
              e.failure_reason().empty() ? "" : ": ", e.failure_reason().c_str());
  if (e.degraded()) std::printf("degraded    %s\n", e.degraded_reason().c_str());
  if (!e.start_waypoint_id().empty()) std::printf("start       %s\n", e.start_waypoint_id().c_str());
  if (!e.robot().empty()) std::printf("robot       %s\n", e.robot().c_str());
  for (const v1::EpisodePart& part : e.parts()) {
    std::printf("  part %d  %-10s %-24s %-10s %6.1f m  %d places%s%s\n", part.round(),
                part.robot().c_str(), part.episode_id().c_str(), StateName(part.state()).c_str(),
                part.distance_walked(), part.waypoint_ids_size(),
                part.failure_reason().empty() ? "" : "  ", part.failure_reason().c_str());
  }
  if (e.found()) {
    std::printf("found at    %s (%.2f, %.2f, %.2f)%s\n", e.found_waypoint_id().c_str(),
                e.found_position().x(), e.found_position().y(), e.found_position().z(),
                e.grasped() ? ", grasped" : "");
  }
  std::printf("walked      %.1f m, %d stops\n", e.distance_walked(), e.stops_size());
  if (e.end_reason() != v1::END_REASON_UNSPECIFIED) {
    std::string reason =
        v1::EndReason_Name(e.end_reason()).substr(std::string("END_REASON_").size());
    std::transform(reason.begin(), reason.end(), reason.begin(),
                   [](unsigned char c) { return c == '_' ? ' ' : std::tolower(c); });
    std::printf(
        "ended       %s%s\n", reason.c_str(),
        e.unsearched_waypoint_ids_size() > 0
            ? absl::StrCat("; never searched: ", absl::StrJoin(e.unsearched_waypoint_ids(), ", "))
                  .c_str()
            : "");
  }
  // The first estimate the search gave, beside what the episode took.
  for (const v1::EpisodeEvent& event : e.events()) {
    if (!event.has_seconds_left() || IsFinal(event.state())) continue;
    if (e.has_finished()) {
      std::printf("first ETA   ~%s (at most %s); took %s\n", Minutes(event.seconds_left()).c_str(),
                  Minutes(event.seconds_left_p90()).c_str(),
                  Minutes(static_cast<double>(
                              TimeUtil::DurationToMilliseconds(e.finished() - event.time())) /
                          1000)
                      .c_str());
    }
    break;
  }
  if (e.has_finished()) {
    std::printf(
        "duration    %.1f s\n",
        static_cast<double>(TimeUtil::DurationToMilliseconds(e.finished() - e.started())) / 1000);
  }
  for (const v1::StopResult& s : e.stops()) {
    std::printf("  stop %2d  %-8s p=%.3f  %-9s %6.1f m%s%s\n", s.index(), s.waypoint_id().c_str(),
                s.probability(),
                s.found()     ? "FOUND"
                : s.skipped() ? "skipped"
                              : "empty",
                s.distance_walked(), s.skip_reason().empty() ? "" : "  ", s.skip_reason().c_str());
  }
}

// Prints an exploration's events as they come (a progress line, or JSON lines) to its end.
int FollowExploration(grpc::ClientReader<v1::ExploreEvent>& reader, const char* operation,
                      bool json) {
  v1::ExploreEvent event;
  bool named = false;
  while (reader.Read(&event)) {
    if (json) {
      std::printf("%s\n", Json(event).c_str());
      continue;
    }
    if (!named && !event.exploration_id().empty()) {
      // Said once: the robot goes on when this command stops (Ctrl-C, a dropped connection).
      std::fprintf(stderr,
                   "exploration %s (it goes on without this command: losae explore %s --watch; "
                   "stop it: losae explore %s --cancel)\n",
                   event.exploration_id().c_str(), event.exploration_id().c_str(),
                   event.exploration_id().c_str());
      named = true;
    }
    if (event.waypoint_count() > 0) {  // none: nothing to sweep (every waypoint fresh)
      std::fprintf(stderr, "\r  %swaypoint %d/%d %-8s objects %3d  walked %6.1f m   ",
                   event.robot().empty() ? "" : absl::StrCat(event.robot(), " ").c_str(),
                   event.waypoint_index(), event.waypoint_count(), event.waypoint_id().c_str(),
                   event.objects_so_far(), event.distance_walked());
    }
    // A fleet's own word (its split): no exploration of its own.
    if (event.exploration_id().empty() && !event.done() && !event.message().empty())
      std::fprintf(stderr, "\n  %s\n", event.message().c_str());
    if (event.fresh_waypoint_ids_size() > 0 && !event.done()) {
      std::fprintf(stderr, "\n  swept recently, left out: %s\n",
                   absl::StrJoin(event.fresh_waypoint_ids(), ", ").c_str());
    }
    if (event.done()) {
      std::printf("\n%s%s\n", event.robot().empty() ? "" : absl::StrCat(event.robot(), ": ").c_str(),
                  event.message().c_str());
    }
  }
  const grpc::Status status = reader.Finish();
  if (!status.ok()) return Fail("explore", runtime::FromGrpcStatus(status, operation));
  return 0;
}

// `stale`: only the waypoints no exploration swept within it (infinite: every one asked for).
// `stub`: a robot's orchestrator's, or a fleet's (its robots split the waypoints).
template <typename StubPtr>
int Explore(const StubPtr& stub, const std::string& waypoints, absl::Duration stale, bool json) {
  grpc::ClientContext context;
  v1::ExploreRequest request;
  for (absl::string_view w : absl::StrSplit(waypoints, ',', absl::SkipEmpty()))
    request.add_waypoint_ids(std::string(w));
  if (stale != absl::InfiniteDuration()) {
    // A negative one too: the orchestrator says what is wrong with it.
    *request.mutable_stale_after() =
        TimeUtil::NanosecondsToDuration(absl::ToInt64Nanoseconds(stale));
  }
  auto reader = stub->Explore(&context, request);
  return FollowExploration(*reader, "Explore", json);
}

// Re-attaches to exploration `id` (from its first event), or cancels it.
int ExplorationCommand(const ChannelPtr& addr, const std::string& id, bool cancel, bool json) {
  auto stub = Orchestrator(addr);
  grpc::ClientContext context;
  if (cancel) {
    v1::CancelExplorationRequest request;
    request.set_exploration_id(id);
    v1::CancelExplorationResponse response;
    const grpc::Status status = stub->CancelExploration(&context, request, &response);
    if (!status.ok()) return Fail("explore", runtime::FromGrpcStatus(status, "CancelExploration"));
    std::printf("%s: %s\n", id.c_str(),
                absl::AsciiStrToLower(v1::ExplorationState_Name(response.state())
                                          .substr(sizeof("EXPLORATION_STATE_") - 1))
                    .c_str());
    return 0;
  }
  v1::WatchExplorationRequest request;
  request.set_exploration_id(id);
  auto reader = stub->WatchExploration(&context, request);
  return FollowExploration(*reader, "WatchExploration", json);
}

// Follows an episode's events with a live progress line; returns the last event's state.
v1::EpisodeState Follow(grpc::ClientReader<v1::EpisodeEvent>* reader, bool json, std::string* id) {
  v1::EpisodeEvent event;
  v1::EpisodeState state = v1::EPISODE_STATE_UNSPECIFIED;
  std::optional<v1::EpisodeState> shown;
  while (reader->Read(&event)) {
    *id = event.episode_id();
    state = event.state();
    if (json) {
      std::printf("%s\n", Json(event).c_str());
      continue;
    }
    // One line, overwritten by the next event, kept when it is the plan, the find or the grasp.
    if (shown.has_value() && KeepsLine(*shown, state)) std::fputs("\n", stderr);
    std::fprintf(stderr, "\r\033[K%s", LiveLine(event, TerminalColumns()).c_str());
    shown = state;
  }
  if (!json && shown.has_value()) std::fputs("\n", stderr);
  return state;
}

// `stub`: a SearchOrchestrator's or a FleetService's (the same episode calls).
template <typename StubPtr>
int Find(const StubPtr& stub, const v1::FindObjectRequest& request, bool json) {
  grpc::ClientContext context;
  auto reader = stub->FindObject(&context, request);
  std::string id;
  const v1::EpisodeState state = Follow(reader.get(), json, &id);
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return Fail("find", runtime::FromGrpcStatus(status, "FindObject"));
  if (!json) {
    grpc::ClientContext get_context;
    v1::GetEpisodeRequest get;
    get.set_episode_id(id);
    v1::Episode episode;
    if (stub->GetEpisode(&get_context, get, &episode).ok()) PrintSummary(episode);
  }
  return state == v1::EPISODE_STATE_SUCCEEDED ? 0 : 3;
}

template <typename StubPtr>
int Episodes(const StubPtr& stub, int limit, bool json) {
  grpc::ClientContext context;
  v1::ListEpisodesRequest request;
  request.set_limit(limit);
  v1::ListEpisodesResponse response;
  const grpc::Status status = stub->ListEpisodes(&context, request, &response);
  if (!status.ok()) return Fail("episodes", runtime::FromGrpcStatus(status, "ListEpisodes"));
  if (json) {
    std::printf("%s\n", Json(response).c_str());
    return 0;
  }
  std::printf("%-24s %-20s %-18s %-10s %8s %6s\n", "episode", "target", "method", "outcome",
              "walked", "stops");
  for (const v1::Episode& e : response.episodes()) {
    std::printf("%-24s %-20s %-18s %-10s %6.1f m %6d\n", e.id().c_str(),
                e.request().target_label().c_str(),
                absl::StrCat(e.request().method(), e.request().replan() ? "+replan" : "").c_str(),
                StateName(e.state()).c_str(), e.distance_walked(), e.stops_size());
  }
  return 0;
}

// Follows episode `id` first with `watch`, then prints its record; nullopt (said) on an error.
template <typename StubPtr>
std::optional<v1::Episode> ShowEpisode(const StubPtr& stub, const std::string& id, bool json,
                                       bool watch) {
  if (watch) {
    grpc::ClientContext context;
    v1::WatchEpisodeRequest request;
    request.set_episode_id(id);
    auto reader = stub->WatchEpisode(&context, request);
    std::string seen;
    Follow(reader.get(), json, &seen);
    const grpc::Status status = reader->Finish();
    if (!status.ok()) {
      Fail("episode", runtime::FromGrpcStatus(status, "WatchEpisode"));
      return std::nullopt;
    }
  }
  grpc::ClientContext context;
  v1::GetEpisodeRequest request;
  request.set_episode_id(id);
  v1::Episode episode;
  const grpc::Status status = stub->GetEpisode(&context, request, &episode);
  if (!status.ok()) {
    Fail("episode", runtime::FromGrpcStatus(status, "GetEpisode"));
    return std::nullopt;
  }
  if (json) {
    std::printf("%s\n", Json(episode).c_str());
  } else {
    PrintSummary(episode);
  }
  return episode;
}

int Episode(const ChannelPtr& addr, const std::string& id, const std::string& plot,
            const std::string& world_path, bool json, bool watch) {
  auto stub = Orchestrator(addr);
  std::optional<v1::Episode> shown = ShowEpisode(stub, id, json, watch);
  if (!shown.has_value()) return 1;
  const v1::Episode& episode = *shown;
  if (!plot.empty() && world_path.empty()) {
    // The orchestrator draws it on the robot's map (GetEpisodeMap).
    grpc::ClientContext map_context;
    v1::GetEpisodeMapRequest map_request;
    map_request.set_episode_id(id);
    v1::GetEpisodeMapResponse map;
    const grpc::Status drawn = stub->GetEpisodeMap(&map_context, map_request, &map);
    if (!drawn.ok()) return Fail("episode", runtime::FromGrpcStatus(drawn, "GetEpisodeMap"));
    std::ofstream out(plot, std::ios::binary);
    out.write(map.png().data(), static_cast<std::streamsize>(map.png().size()));
    if (!out.good()) return Fail("episode", absl::UnavailableError("cannot write " + plot));
    std::fprintf(stderr, "wrote %s\n", plot.c_str());
  } else if (!plot.empty()) {
    grpc::ClientContext objects_context;
    v1::ListObjectsResponse objects;
    (void)stub->ListObjects(&objects_context, {}, &objects);
    absl::StatusOr<world::World> world = world::LoadWorldFile(world_path);
    if (!world.ok()) return Fail("episode", world.status());
    if (absl::Status s = PlotEpisode(episode, objects, &*world, plot); !s.ok()) {
      return Fail("episode", s);
    }
    std::fprintf(stderr, "wrote %s\n", plot.c_str());
  }
  return 0;
}

int Objects(const ChannelPtr& addr, const std::string& label, const std::string& waypoint,
            bool json) {
  auto stub = Orchestrator(addr);
  grpc::ClientContext context;
  v1::ListObjectsRequest request;
  request.set_label(label);
  request.set_waypoint_id(waypoint);
  v1::ListObjectsResponse response;
  const grpc::Status status = stub->ListObjects(&context, request, &response);
  if (!status.ok()) return Fail("objects", runtime::FromGrpcStatus(status, "ListObjects"));
  if (json) {
    std::printf("%s\n", Json(response).c_str());
    return 0;
  }
  std::printf("%-6s %-22s %-8s %-24s %5s %5s\n", "id", "label", "waypoint", "position (m)", "conf",
              "seen");
  for (const v1::SeenObject& o : response.objects()) {
    std::printf("%-6s %-22s %-8s %6.2f %6.2f %6.2f     %5.2f %5d\n", o.id().c_str(),
                o.label().c_str(), o.waypoint_id().c_str(), o.position().x(), o.position().y(),
                o.position().z(), o.confidence(), o.sightings());
  }
  std::printf("%d objects\n", response.objects_size());
  return 0;
}

template <typename StubPtr>
int Cancel(const StubPtr& stub, const std::string& id) {
  grpc::ClientContext context;
  v1::CancelEpisodeRequest request;
  request.set_episode_id(id);
  v1::CancelEpisodeResponse response;
  const grpc::Status status = stub->CancelEpisode(&context, request, &response);
  if (!status.ok()) return Fail("cancel", runtime::FromGrpcStatus(status, "CancelEpisode"));
  std::printf("%s: %s\n", id.c_str(), StateName(response.state()).c_str());
  return 0;
}

// The fleet's robots: whether each orchestrator answers, where its robot stands, what it does.
int Robots(const ChannelPtr& addr, bool json) {
  auto stub = v1::FleetService::NewStub(addr);
  grpc::ClientContext context;
  v1::ListRobotsResponse response;
  const grpc::Status status = stub->ListRobots(&context, {}, &response);
  if (!status.ok()) return Fail("robots", runtime::FromGrpcStatus(status, "ListRobots"));
  if (json) {
    std::printf("%s\n", Json(response).c_str());
    return 0;
  }
  std::printf("%-12s %-22s %-10s %-10s %-34s %s\n", "robot", "orchestrator", "answers",
              "waypoint", "pace (the split prices it at)", "doing");
  for (const v1::FleetRobot& r : response.robots()) {
    const std::string doing =
        !r.episode_id().empty()
            ? absl::StrCat("searching ", r.episode_id(), " of ", r.fleet_episode_id())
            : (r.reachable() ? (r.status().connected() ? "idle" : "not taken yet") : r.error());
    // The time model its next search prices with, and whether its own work taught it.
    const v1::TimeModel& model = r.status().time_model();
    const std::string pace =
        !r.status().has_time_model()
            ? "-"
            : absl::StrFormat("%.2g m/s, scan %.3g+%.3g/obj s, %s", model.walk_speed_mps(),
                              model.scan_seconds_per_stop(), model.scan_seconds_per_object(),
                              model.walks() + model.scans() > 0
                                  ? absl::StrCat(model.walks(), " walks ", model.scans(), " scans")
                                  : std::string("defaults"));
    std::printf("%-12s %-22s %-10s %-10s %-34s %s\n", r.name().c_str(), r.address().c_str(),
                r.reachable() ? "yes" : "no",
                r.status().waypoint_id().empty() ? "-" : r.status().waypoint_id().c_str(),
                pace.c_str(), doing.c_str());
  }
  return 0;
}

int Resolve(const ChannelPtr& addr, const std::string& text, bool json) {
  auto stub = Orchestrator(addr);
  grpc::ClientContext context;
  v1::ResolveTargetRequest request;
  request.set_text(text);
  request.set_max_suggestions(5);
  v1::ResolveTargetResponse response;
  const grpc::Status status = stub->ResolveTarget(&context, request, &response);
  if (!status.ok()) return Fail("resolve", runtime::FromGrpcStatus(status, "ResolveTarget"));
  if (json) {
    std::printf("%s\n", Json(response).c_str());
    return response.resolved_label().empty() ? 1 : 0;
  }
  if (response.resolved_label().empty()) {
    std::printf("\"%s\": no label the detector (%s) knows\n", text.c_str(),
                response.detector().c_str());
  } else {
    std::printf("\"%s\" → %s (%s)\n", text.c_str(), response.resolved_label().c_str(),
                v1::LabelMatch_Name(response.match()).c_str());
  }
  std::printf("nearest: %s\n", absl::StrJoin(response.suggestions(), ", ").c_str());
  return response.resolved_label().empty() ? 1 : 0;
}

int Forget(const ChannelPtr& addr, const std::vector<std::string>& ids, bool all) {
  auto stub = Orchestrator(addr);
  grpc::ClientContext context;
  v1::ForgetObjectsRequest request;
  for (const std::string& id : ids) request.add_object_ids(id);
  request.set_all(all);
  v1::ForgetObjectsResponse response;
  const grpc::Status status = stub->ForgetObjects(&context, request, &response);
  if (!status.ok()) return Fail("forget", runtime::FromGrpcStatus(status, "ForgetObjects"));
  std::printf("forgot %d objects\n", response.removed());
  return 0;
}

}  // namespace

int RunOrchestratorCommand(const std::string& verb, const CommandArgs& args) {
  runtime::ChannelOptions server;  // empty address: the orchestrator's, or with --fleet the fleet's
  std::string& addr_flag = server.address;
  std::string method, solver, plot, world, label, waypoint;
  bool replan = false, no_grasp = false, no_approach = false, no_return = false, json = false,
       watch = false, all = false, cancel = false, fleet = false;
  double min_confidence = -1, stop_mass = -1;
  int limit = 20;
  config::FlagSet flags(absl::StrCat("losae ", verb), "Talk to losae-orchestrator.");
  flags.AddString("addr", &addr_flag,
                  "losae-orchestrator (default 127.0.0.1:50051), or with --fleet and for robots "
                  "losae-fleet (default 127.0.0.1:50055)");
  runtime::AddChannelFlags(flags, "", &server, /*with_token=*/true);
  flags.AddString(
      "method", &method,
      "find: losae | expected_distance | room_search | hottest_object | hottest_waypoint");
  flags.AddString("solver", &solver, "find: auto | exact | heuristic");
  flags.AddBool("replan", &replan, "find: re-plan after each empty stop");
  flags.AddBool("no_grasp", &no_grasp, "find: do not grasp the target");
  flags.AddBool("no_approach", &no_approach, "find: do not walk up to the target");
  flags.AddBool("no_return", &no_return, "find: stay where the target was found");
  flags.AddDouble("min_confidence", &min_confidence, "find: detection threshold");
  flags.AddDouble("stop_mass", &stop_mass,
                  "find: give up once the visited stops hold this probability");
  flags.AddString("plot", &plot, "episode: draw the farm, route, path and find into this PNG");
  flags.AddString("world", &world,
                  "episode --plot: draw on this world file (rooms, edges) instead of asking the "
                  "orchestrator (GetEpisodeMap, the robot's map)");
  flags.AddBool("watch", &watch,
                "episode: follow a running episode's events first; explore ID: re-attach to "
                "that exploration");
  flags.AddBool("cancel", &cancel, "explore ID: stop that exploration");
  flags.AddString("label", &label, "objects: only this label");
  flags.AddString("waypoint", &waypoint,
                  "objects: only at this waypoint; explore, find: only these (comma-separated)");
  std::string& waypoints = waypoint;
  flags.AddString("waypoints", &waypoints,
                  "explore: refresh only these; find: search only these (comma-separated; as "
                  "--waypoint)");
  absl::Duration stale = absl::InfiniteDuration();
  flags.AddDuration("stale", &stale,
                    "explore: only the waypoints no exploration swept within this long (2h, "
                    "30m; 0s: all of them; inf: no such filter): a refresh of the memory "
                    "without a full exploration");
  flags.AddBool("all", &all, "forget: the whole memory");
  flags.AddInt("limit", &limit, "episodes: how many, newest first");
  flags.AddBool("json", &json, "print JSON");
  flags.AddBool("fleet", &fleet,
                "explore, find, episodes, episode, cancel: ask losae-fleet at --addr (its robots "
                "split the waypoints or the search); robots: the fleet's robots");
  bool help = false;
  absl::StatusOr<std::vector<std::string>> positional =
      ParseCommandFlags(flags, args, kOrchestratorCommandsEnvPrefix, &help);
  if (help) return 0;
  if (!positional.ok()) {
    std::fprintf(stderr, "losae %s: %s\n", verb.c_str(),
                 std::string(positional.status().message()).c_str());
    return 2;
  }
  const size_t n = positional->size();
  auto usage = [&](const char* text) {
    std::fprintf(stderr, "usage: losae %s\n", text);
    return 2;
  };
  if (addr_flag.empty())
    addr_flag = fleet || verb == "robots" ? "127.0.0.1:50055" : "127.0.0.1:50051";
  absl::StatusOr<ChannelPtr> addr = runtime::MakeChannel(server);
  if (!addr.ok()) return Fail(absl::StrCat("losae ", verb), addr.status());
  if (verb == "robots") return n == 0 ? Robots(*addr, json) : usage("robots [--addr FLEET]");
  if (verb == "explore") {
    if (n == 1 && (watch || cancel)) return ExplorationCommand(*addr, (*positional)[0], cancel, json);
    if (n == 0) {
      return fleet ? Explore(v1::FleetService::NewStub(*addr), waypoint, stale, json)
                   : Explore(Orchestrator(*addr), waypoint, stale, json);
    }
    return usage("explore [--waypoints W1,W2] [--stale 2h] [--addr A] | explore ID "
                          "--watch | explore ID --cancel");
  }
  if (verb == "find") {
    if (n != 1) {
      return usage("find TARGET [--method M] [--replan] [--no_grasp] [--waypoints W1,W2] [--json]");
    }
    v1::FindObjectRequest request;
    request.set_target_label((*positional)[0]);
    for (absl::string_view w : absl::StrSplit(waypoints, ',', absl::SkipEmpty()))
      request.add_waypoint_ids(std::string(w));
    request.set_method(method);
    request.set_solver(solver);
    request.set_replan(replan);
    if (no_grasp) request.set_grasp(false);
    if (no_approach) request.set_approach(false);
    if (no_return) request.set_return_to_start(false);
    if (min_confidence >= 0) request.set_min_confidence(min_confidence);
    if (stop_mass >= 0) request.set_stop_mass(stop_mass);
    return fleet ? Find(v1::FleetService::NewStub(*addr), request, json)
                 : Find(Orchestrator(*addr), request, json);
  }
  if (verb == "episodes") {
    if (n != 0) return usage("episodes [--limit N] [--fleet]");
    return fleet ? Episodes(v1::FleetService::NewStub(*addr), limit, json)
                 : Episodes(Orchestrator(*addr), limit, json);
  }
  if (verb == "episode" && fleet) {
    if (n != 1 || !plot.empty()) return usage("episode ID --fleet [--watch] [--json] (no --plot)");
    return ShowEpisode(v1::FleetService::NewStub(*addr), (*positional)[0], json, watch).has_value() ? 0 : 1;
  }
  if (verb == "episode") {
    return n == 1 ? Episode(*addr, (*positional)[0], plot, world, json, watch)
                  : usage("episode ID [--watch] [--plot out.png --world F] [--json]");
  }
  if (verb == "objects")
    return n == 0 ? Objects(*addr, label, waypoint, json)
                  : usage("objects [--label L] [--waypoint W]");
  if (verb == "cancel") {
    if (n != 1) return usage("cancel ID [--fleet]");
    return fleet ? Cancel(v1::FleetService::NewStub(*addr), (*positional)[0])
                 : Cancel(Orchestrator(*addr), (*positional)[0]);
  }
  if (verb == "resolve")
    return n == 1 ? Resolve(*addr, (*positional)[0], json) : usage("resolve TEXT");
  if (verb == "forget") {
    return (n > 0) != all ? Forget(*addr, *positional, all) : usage("forget ID... | forget --all");
  }
  return usage("explore | find | episodes | episode | objects | forget | cancel | resolve | robots");
}

int RunSimCommand(const CommandArgs& args) {
  runtime::ChannelOptions sim;
  sim.address = "127.0.0.1:50060";
  std::string world_path;
  int trial = 0;
  config::FlagSet flags("losae sim place --world F --trial N | truth | speed SCALE",
                        "Control losae-spot-sim for a demo or a test: place stages a trial (the "
                        "robot to its start, the target where the trial puts it); speed sets the "
                        "time scale of its motion (0 instant, 1 real time).");
  flags.AddString("addr", &sim.address, "losae-spot-sim (started with --sim_control)");
  runtime::AddChannelFlags(flags, "", &sim, /*with_token=*/true);
  flags.AddString("world", &world_path, "place: the world file whose trial to stage");
  flags.AddInt("trial", &trial, "place: the trial's index");
  bool help = false;
  absl::StatusOr<std::vector<std::string>> positional =
      ParseCommandFlags(flags, args, CommandEnvPrefix("sim"), &help);
  if (help) return 0;
  const bool speed = positional.ok() && positional->size() == 2 && (*positional)[0] == "speed";
  if (!positional.ok() || (!speed && (positional->size() != 1 || ((*positional)[0] != "place" &&
                                                                  (*positional)[0] != "truth")))) {
    std::fputs(
        "usage: losae sim place --world F --trial N | losae sim truth | losae sim speed SCALE  "
        "[--addr A]\n",
        stderr);
    return 2;
  }
  absl::StatusOr<ChannelPtr> channel = runtime::MakeChannel(sim);
  if (!channel.ok()) return Fail("sim", channel.status());
  auto stub = v1::SimControl::NewStub(*channel);
  if (speed) {
    double scale = 0;
    if (!absl::SimpleAtod((*positional)[1], &scale)) {
      return Fail("sim speed",
                  absl::InvalidArgumentError(absl::StrCat(
                      "\"", (*positional)[1], "\" is not a number (0 instant, 1 real time)")));
    }
    v1::SetTimeScaleRequest request;
    request.set_time_scale(scale);
    grpc::ClientContext context;
    v1::SetTimeScaleResponse response;
    const grpc::Status status = stub->SetTimeScale(&context, request, &response);
    if (!status.ok()) return Fail("sim speed", runtime::FromGrpcStatus(status, "SetTimeScale"));
    std::printf("the simulated robot moves at time scale %g\n", request.time_scale());
    return 0;
  }
  if ((*positional)[0] == "truth") {
    grpc::ClientContext context;
    v1::GetGroundTruthResponse truth;
    const grpc::Status status = stub->GetGroundTruth(&context, {}, &truth);
    if (!status.ok()) return Fail("sim truth", runtime::FromGrpcStatus(status, "GetGroundTruth"));
    std::printf("%s\n", Json(truth).c_str());
    return 0;
  }
  absl::StatusOr<world::World> world = world::LoadWorldFile(world_path);
  if (!world.ok()) return Fail("sim place", world.status());
  if (trial < 0 || trial >= static_cast<int>(world->trials.size())) {
    return Fail("sim place", absl::InvalidArgumentError(
                                 absl::StrCat("the world has ", world->trials.size(), " trials")));
  }
  const world::Trial& t = world->trials[static_cast<size_t>(trial)];
  // The robot to the trial's start first: Reset reloads the farm (without earlier placements) with
  // the robot standing there. A "random" start leaves it where it is.
  if (!t.random_start()) {
    grpc::ClientContext reset_context;
    v1::ResetRequest reset;
    reset.set_start_waypoint_id(t.start);
    v1::ResetResponse reset_response;
    const grpc::Status reset_status = stub->Reset(&reset_context, reset, &reset_response);
    if (!reset_status.ok())
      return Fail("sim place", runtime::FromGrpcStatus(reset_status, "Reset"));
  }
  const v1::PlaceObjectRequest request = tools::PlaceTrialTarget(*world, t);
  const int marker = request.marker_id();
  grpc::ClientContext context;
  v1::PlaceObjectResponse response;
  const grpc::Status status = stub->PlaceObject(&context, request, &response);
  if (!status.ok()) return Fail("sim place", runtime::FromGrpcStatus(status, "PlaceObject"));
  std::printf("placed %s (marker %d) at (%.2f, %.2f, %.2f) near %s; %s\n", t.target.c_str(), marker,
              t.target_xyz[0], t.target_xyz[1], t.target_xyz[2], t.target_waypoint.c_str(),
              t.random_start() ? "the robot stays where it is (the trial's start is random)"
                               : absl::StrCat("the robot moved to the start, ", t.start).c_str());
  return 0;
}

}  // namespace losae::cli
