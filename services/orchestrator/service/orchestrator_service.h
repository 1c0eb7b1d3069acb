// The SearchOrchestrator API: one robot activity at a time (an exploration or an episode), episodes
// on their own thread so a client that goes away does not stop the robot, watchers re-attaching to
// the event log, the object memory and the episode store behind it.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_SERVICE_ORCHESTRATOR_SERVICE_H_
#define LOSAE_SERVICES_ORCHESTRATOR_SERVICE_ORCHESTRATOR_SERVICE_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/runtime/access_gate.h"
#include "losae/v1/orchestrator.grpc.pb.h"
#include "prometheus/counter.h"
#include "prometheus/family.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/episode_runner.h"
#include "services/orchestrator/core/episode_store.h"
#include "services/orchestrator/core/explorer.h"
#include "services/orchestrator/core/object_memory.h"
#include "services/orchestrator/core/robot_session.h"
#include "services/orchestrator/core/target_resolution.h"

namespace losae::orchestrator {

struct OrchestratorDeps {
  std::function<std::unique_ptr<spot::Robot>()> make_robot;
  std::unique_ptr<ReasoningClient> reasoning;
  std::unique_ptr<PlanningClient> planning;
  std::unique_ptr<PerceptionClient> perception;
  std::unique_ptr<ObjectMemory> memory;
  std::unique_ptr<EpisodeStore> store;
  // Tokens and rate limits in front of every method; null: open (tests, a trusted network).
  std::unique_ptr<runtime::AccessGate> gate;
  // The farm's calibration samples and the robot's time model; null: nothing learned.
  std::unique_ptr<LearnedStore> learned;
};

struct OrchestratorConfig {
  RobotSessionConfig robot;
  ExploreConfig explore;
  EpisodeConfig episode;
  // A FindObject episode is cancelled once it has run this long.
  absl::Duration episode_deadline = absl::Minutes(30);

  absl::Status Validate() const;
};

class OrchestratorServiceImpl final : public v1::SearchOrchestrator::Service {
 public:
  OrchestratorServiceImpl(OrchestratorDeps deps, OrchestratorConfig config,
                          prometheus::Registry& registry);
  // Cancels a running episode or exploration and waits for its thread.
  ~OrchestratorServiceImpl() override;

  grpc::Status Explore(grpc::ServerContext* context, const v1::ExploreRequest* request,
                       grpc::ServerWriter<v1::ExploreEvent>* writer) override;
  grpc::Status WatchExploration(grpc::ServerContext* context,
                                const v1::WatchExplorationRequest* request,
                                grpc::ServerWriter<v1::ExploreEvent>* writer) override;
  grpc::Status CancelExploration(grpc::ServerContext* context,
                                 const v1::CancelExplorationRequest* request,
                                 v1::CancelExplorationResponse* response) override;
  grpc::Status FindObject(grpc::ServerContext* context, const v1::FindObjectRequest* request,
                          grpc::ServerWriter<v1::EpisodeEvent>* writer) override;
  grpc::Status WatchEpisode(grpc::ServerContext* context, const v1::WatchEpisodeRequest* request,
                            grpc::ServerWriter<v1::EpisodeEvent>* writer) override;
  grpc::Status GetEpisode(grpc::ServerContext* context, const v1::GetEpisodeRequest* request,
                          v1::Episode* response) override;
  grpc::Status ListEpisodes(grpc::ServerContext* context, const v1::ListEpisodesRequest* request,
                            v1::ListEpisodesResponse* response) override;
  grpc::Status CancelEpisode(grpc::ServerContext* context, const v1::CancelEpisodeRequest* request,
                             v1::CancelEpisodeResponse* response) override;
  grpc::Status ResolveTarget(grpc::ServerContext* context, const v1::ResolveTargetRequest* request,
                             v1::ResolveTargetResponse* response) override;
  grpc::Status ListObjects(grpc::ServerContext* context, const v1::ListObjectsRequest* request,
                           v1::ListObjectsResponse* response) override;
  grpc::Status GetEpisodeMap(grpc::ServerContext* context, const v1::GetEpisodeMapRequest* request,
                             v1::GetEpisodeMapResponse* response) override;
  grpc::Status GetFarmMap(grpc::ServerContext* context, const v1::GetFarmMapRequest* request,
                          v1::GetFarmMapResponse* response) override;
  grpc::Status GetFarm(grpc::ServerContext* context, const v1::GetFarmRequest* request,
                       v1::GetFarmResponse* response) override;
  grpc::Status GetRobotStatus(grpc::ServerContext* context,
                              const v1::GetRobotStatusRequest* request,
                              v1::GetRobotStatusResponse* response) override;
  grpc::Status ForgetObjects(grpc::ServerContext* context, const v1::ForgetObjectsRequest* request,
                             v1::ForgetObjectsResponse* response) override;

 private:
  struct Active {
    std::mutex mu;
    std::condition_variable changed;
    v1::Episode snapshot;
    // The newest live event (not kept in the snapshot), its number, and how many of the
    // snapshot's events it follows: a watcher sends it only if no kept event came since.
    v1::EpisodeEvent live;
    int64_t live_seq = 0;
    int live_after = 0;
    bool done = false;
    std::atomic<bool> cancel{false};
    std::thread thread;
  };
  // An exploration on its own thread: its events (numbered from 1), how it ended.
  struct Exploration {
    std::string id;
    std::mutex mu;
    std::condition_variable changed;
    std::vector<v1::ExploreEvent> events;
    bool done = false;
    absl::Status outcome;
    std::atomic<bool> cancel{false};
    std::thread thread;
  };
  struct RunningEpisode {
    std::string id;
    std::string target;
  };
  // Called with mu_ held (mu_ before an episode's mu, never the other way): the episode that has
  // not ended yet, if any.
  std::optional<RunningEpisode> StillRunning();
  grpc::Status Admit(const grpc::ServerContext& context);
  // The robot, connected on first use (and again after a failure). Only the request that set
  // taking_robot_ or exploring_ calls it, without mu_.
  absl::StatusOr<RobotSession*> Robot();
  // The refusal while another request is taking the robot.
  static grpc::Status RobotBeingTaken();
  // Streams an active episode's events until it ends or the client leaves, from the kept event
  // after the first `skip` (WatchEpisodeRequest.from_sequence; 0: from the first).
  grpc::Status Follow(grpc::ServerContext* context, const std::shared_ptr<Active>& active,
                      grpc::ServerWriter<v1::EpisodeEvent>* writer, int64_t skip = 0);
  // The same for an exploration's events; at its end, the exploration's outcome.
  static grpc::Status FollowExploration(grpc::ServerContext* context,
                                        const std::shared_ptr<Exploration>& exploration,
                                        grpc::ServerWriter<v1::ExploreEvent>* writer,
                                        int64_t skip);
  // The running or last exploration if it is `exploration_id`, else NOT_FOUND.
  absl::StatusOr<std::shared_ptr<Exploration>> FindExploration(const std::string& exploration_id);
  void Publish(const std::shared_ptr<Active>& active, const v1::Episode& episode);
  static void PublishLive(const std::shared_ptr<Active>& active, const v1::EpisodeEvent& event);
  void Record(const v1::Episode& episode);
  std::shared_ptr<Active> Current();
  // The robot's map as last read (kept in the store, so it outlives a restart); FAILED_PRECONDITION
  // before the robot was ever taken.
  absl::StatusOr<v1::WaypointGraph> Map();
  void RememberMap(const v1::WaypointGraph& map);
  // The remembered objects, for pictures.
  absl::StatusOr<std::vector<v1::SeenObject>> RememberedObjects();
  // `draw` on the map with the remembered objects, in one of the drawing slots.
  absl::StatusOr<std::string> DrawOnMap(
      const std::function<absl::StatusOr<std::string>(const v1::WaypointGraph&,
                                                      const std::vector<v1::SeenObject>&)>& draw);
  // Pictures cost CPU and memory (a 4096 × 4096 one 48 MB): this many at once, the rest
  // RESOURCE_EXHAUSTED.
  static constexpr int kMaxDrawings = 2;
  std::atomic<int> drawings_{0};
  // The episode in progress if it is `episode_id`, else null (the store has it, or nobody does).
  std::shared_ptr<Active> Running(const std::string& episode_id);

  OrchestratorDeps deps_;
  OrchestratorConfig config_;
  TargetResolver resolver_;
  std::mutex map_mu_;  // guards map_
  std::optional<v1::WaypointGraph> map_;
  std::mutex mu_;  // guards active_, exploration_, exploring_, taking_robot_
  // Read and written only by the request holding the robot: one with taking_robot_ or exploring_
  // set (no episode starts meanwhile), or an episode's thread through the pointer it was given.
  // Shared with GetRobotStatus, which reads the robot's status without taking it: it copies the
  // pointer under robot_ptr_mu_, which the holder takes to replace it.
  std::shared_ptr<RobotSession> robot_;
  std::mutex robot_ptr_mu_;
  std::shared_ptr<Active> active_;
  // The running exploration (exploring_ set), or the last one: what WatchExploration re-attaches to.
  std::shared_ptr<Exploration> exploration_;
  bool exploring_ = false;
  // A FindObject is connecting the robot (outside mu_); requests for the robot are refused.
  bool taking_robot_ = false;

  prometheus::Family<prometheus::Counter>& episodes_;
  prometheus::Family<prometheus::Histogram>& duration_;
  prometheus::Family<prometheus::Histogram>& distance_;
  prometheus::Histogram& stops_;
  prometheus::Family<prometheus::Gauge>& state_;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_SERVICE_ORCHESTRATOR_SERVICE_H_
