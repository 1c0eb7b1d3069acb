// Orchestrator load benchmark (tools/bench.sh orchestrator): the whole stack on loopback (the tiny
// farm, the simulator slowed to 20 ms a call so an episode lasts seconds); one FindObject episode
// runs while 200 concurrent clients read GetEpisode / ListObjects / ListEpisodes. Reports the read
// latencies (p50, p99, max), errors, and whether the episode ended as the same episode without
// load.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "losae/v1/orchestrator.grpc.pb.h"
#include "losae/v1/sim_control.grpc.pb.h"
#include "tests/testing/subprocess.h"

namespace losae {
namespace {

constexpr int kClients = 200;
constexpr int kCallsPerClient = 60;

testing::RunningService Start(const std::string& binary, const std::vector<std::string>& args) {
  absl::StatusOr<testing::RunningService> s =
      testing::StartService(binary, args, absl::Seconds(60));
  if (!s.ok()) {
    std::fprintf(stderr, "cannot start %s: %s\n", binary.c_str(),
                 std::string(s.status().message()).c_str());
    std::exit(1);
  }
  return *std::move(s);
}

v1::Episode RunEpisode(v1::SearchOrchestrator::Stub& stub, std::string* id_out = nullptr,
                       std::atomic<bool>* started = nullptr) {
  grpc::ClientContext context;
  v1::FindObjectRequest request;
  request.set_target_label("nails");
  request.set_grasp(false);  // the nails stay where they are for the next episode
  auto reader = stub.FindObject(&context, request);
  v1::EpisodeEvent event;
  std::string id;
  while (reader->Read(&event)) {
    id = event.episode_id();
    if (id_out != nullptr && id_out->empty()) *id_out = id;
    if (started != nullptr) *started = true;
  }
  (void)reader->Finish();
  grpc::ClientContext get_context;
  v1::GetEpisodeRequest get;
  get.set_episode_id(id);
  v1::Episode episode;
  (void)stub.GetEpisode(&get_context, get, &episode);
  return episode;
}

int Main() {
  const std::string world = LOSAE_SOURCE_DIR "/tools/worlds/tiny.json";
  const std::string dir = "/tmp/losae-orchestrator-bench-" + std::to_string(getpid());
  std::system(("mkdir -p " + dir).c_str());
  std::ofstream(dir + "/password") << "bench\n";
  testing::RunningService sim = Start(
      LOSAE_SPOT_SIM,
      {"--world=" + world, "--start=d", "--username=op", "--password_file=" + dir + "/password",
       "--sim_control"});
  testing::RunningService planning = Start(LOSAE_PLANNING, {});
  testing::RunningService reasoning = Start(LOSAE_REASONING, {});
  testing::RunningService perception = Start(LOSAE_PERCEPTION, {"--label_map=" + world});
  testing::RunningService orchestrator = Start(
      LOSAE_ORCHESTRATOR,
      {"--robot_addr=" + sim.address(), "--robot_username=op",
       "--robot_password_file=" + dir + "/password", "--reasoning_addr=" + reasoning.address(),
       "--planning_addr=" + planning.address(), "--perception_addr=" + perception.address(),
       "--db=" + dir + "/orchestrator.db", "--rate_limit=false"});
  auto stub = v1::SearchOrchestrator::NewStub(
      grpc::CreateChannel(orchestrator.address(), grpc::InsecureChannelCredentials()));
  auto sim_stub = v1::SimControl::NewStub(
      grpc::CreateChannel(sim.address(), grpc::InsecureChannelCredentials()));
  {
    grpc::ClientContext context;
    auto reader = stub->Explore(&context, {});
    v1::ExploreEvent event;
    while (reader->Read(&event)) {
    }
    if (!reader->Finish().ok()) return 1;
    grpc::ClientContext place_context;
    v1::PlaceObjectRequest place;
    place.set_label("nails");
    place.mutable_position()->set_x(4.6);
    place.mutable_position()->set_y(0.7);
    place.mutable_position()->set_z(0.8);
    place.set_waypoint_id("b");
    place.set_marker_id(249);
    v1::PlaceObjectResponse placed;
    if (!sim_stub->PlaceObject(&place_context, place, &placed).ok()) return 1;
    grpc::ClientContext faults_context;
    v1::SetFaultsRequest faults;
    faults.set_added_latency_ms(20);
    v1::SetFaultsResponse set;
    if (!sim_stub->SetFaults(&faults_context, faults, &set).ok()) return 1;
  }
  // The same episode without load, as the reference (it returns to where it started); the first run
  // records where the nails were found, which every later search weighs alike.
  (void)RunEpisode(*stub);
  const auto quiet_start = std::chrono::steady_clock::now();
  const v1::Episode quiet = RunEpisode(*stub);
  const double quiet_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - quiet_start).count();

  for (const int think_ms : {0, 100}) {
    {
      // Slow the robot so that the episode (and its writes) spans the reads.
      grpc::ClientContext faults_context;
      v1::SetFaultsRequest faults;
      faults.set_added_latency_ms(think_ms == 0 ? 60 : 200);
      v1::SetFaultsResponse set;
      if (!sim_stub->SetFaults(&faults_context, faults, &set).ok()) return 1;
    }
    std::string running_id;
    std::atomic<bool> started{false}, finished{false};
    v1::Episode loaded;
    std::thread episode([&] {
      loaded = RunEpisode(*stub, &running_id, &started);
      finished = true;
    });
    while (!started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::vector<std::shared_ptr<grpc::Channel>> channels;
    for (int i = 0; i < 8; ++i) {
      grpc::ChannelArguments args;
      args.SetInt("grpc.channel_id", i);  // distinct channels, not one shared subchannel
      channels.push_back(grpc::CreateCustomChannel(orchestrator.address(),
                                                   grpc::InsecureChannelCredentials(), args));
    }
    std::mutex mu;
    std::vector<double> latencies;
    std::vector<double> by_method[3];  // GetEpisode, ListObjects, ListEpisodes
    std::atomic<int> errors{0}, during_episode{0};
    std::vector<std::thread> clients;
    const auto load_start = std::chrono::steady_clock::now();
    for (int c = 0; c < kClients; ++c) {
      clients.emplace_back([&, c] {
        auto client =
            v1::SearchOrchestrator::NewStub(channels[static_cast<size_t>(c) % channels.size()]);
        std::vector<double> mine, mine_by_method[3];
        for (int i = 0; i < kCallsPerClient; ++i) {
          if (think_ms > 0)
            std::this_thread::sleep_for(
                std::chrono::milliseconds(think_ms / 2 + (c * 7 + i * 13) % think_ms));
          grpc::ClientContext context;
          context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
          const auto t0 = std::chrono::steady_clock::now();
          if (!finished) ++during_episode;
          grpc::Status status;
          switch ((c + i) % 3) {
            case 0: {
              v1::GetEpisodeRequest r;
              r.set_episode_id(running_id);
              v1::Episode e;
              status = client->GetEpisode(&context, r, &e);
              break;
            }
            case 1: {
              v1::ListObjectsResponse o;
              status = client->ListObjects(&context, {}, &o);
              break;
            }
            default: {
              v1::ListEpisodesRequest r;
              r.set_limit(20);
              v1::ListEpisodesResponse l;
              status = client->ListEpisodes(&context, r, &l);
            }
          }
          const double seconds =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          mine.push_back(seconds);
          mine_by_method[(c + i) % 3].push_back(seconds);
          if (!status.ok()) ++errors;
        }
        std::lock_guard<std::mutex> lock(mu);
        latencies.insert(latencies.end(), mine.begin(), mine.end());
        for (int m = 0; m < 3; ++m)
          by_method[m].insert(by_method[m].end(), mine_by_method[m].begin(),
                              mine_by_method[m].end());
      });
    }
    for (std::thread& t : clients) t.join();
    const double load_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
    const bool overlapped = !finished.load();
    episode.join();
    auto quantile = [](std::vector<double>& sorted, double q) {
      return sorted[static_cast<size_t>(q * static_cast<double>(sorted.size() - 1))] * 1e3;
    };
    std::sort(latencies.begin(), latencies.end());
    auto at = [&](double q) { return quantile(latencies, q); };
    std::printf(
        "orchestrator under load, %s: %d clients x %d reads (GetEpisode / ListObjects / "
        "ListEpisodes) in %.1f s "
        "(%.0f reads/s)\n",
        think_ms == 0 ? "closed loop (no pause between reads)"
                      : "each client reading every 50-150 ms",
        kClients, kCallsPerClient, load_seconds,
        static_cast<double>(latencies.size()) / load_seconds);
    std::printf(
        "  errors %d, latency p50 %.1f ms, p99 %.1f ms, max %.1f ms (target p99 < 50 ms, no "
        "errors)\n",
        errors.load(), at(0.5), at(0.99), at(1.0));
    const char* const kMethodNames[3] = {"GetEpisode", "ListObjects", "ListEpisodes"};
    std::string per_method;
    for (int m = 0; m < 3; ++m) {
      std::sort(by_method[m].begin(), by_method[m].end());
      absl::StrAppendFormat(&per_method, "%s%s p50 %.1f / p99 %.1f ms", m == 0 ? "" : ", ",
                            kMethodNames[m], quantile(by_method[m], 0.5),
                            quantile(by_method[m], 0.99));
    }
    std::printf("  by method: %s\n", per_method.c_str());
    std::vector<std::string> quiet_stops, loaded_stops;
    for (const v1::StopResult& st : quiet.stops()) quiet_stops.push_back(st.waypoint_id());
    for (const v1::StopResult& st : loaded.stops()) loaded_stops.push_back(st.waypoint_id());
    // The last-found record moves a few centimetres between episodes (each records its own find),
    // so the walks may differ by as much: the comparison allows 5 cm.
    const bool same = quiet.state() == loaded.state() && quiet_stops == loaded_stops &&
                      std::abs(quiet.distance_walked() - loaded.distance_walked()) < 0.05;
    std::printf(
        "  the reads %s the episode; without load %s, %.2f m, stops %s; under load %s, %.2f m, "
        "stops %s -> %s\n",
        overlapped ? "all ran during"
                   : absl::StrFormat("outlasted (%d of %zu ran during)", during_episode.load(),
                                     latencies.size())
                         .c_str(),
        v1::EpisodeState_Name(quiet.state()).c_str(),
        quiet.distance_walked(), absl::StrJoin(quiet_stops, ",").c_str(),
        v1::EpisodeState_Name(loaded.state()).c_str(), loaded.distance_walked(),
        absl::StrJoin(loaded_stops, ",").c_str(), same ? "unaffected" : "DIFFERENT");
  }
  (void)quiet_seconds;
  std::system(("rm -rf " + dir).c_str());
  return 0;
}

}  // namespace
}  // namespace losae

int main() { return losae::Main(); }
