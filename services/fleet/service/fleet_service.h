// losae.v1.FleetService over FleetSearch: converts, admits, keeps the fleet's episodes (an
// EpisodeStore of their own) and streams them.
#ifndef LOSAE_SERVICES_FLEET_SERVICE_FLEET_SERVICE_H_
#define LOSAE_SERVICES_FLEET_SERVICE_FLEET_SERVICE_H_

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/runtime/access_gate.h"
#include "losae/v1/fleet.grpc.pb.h"
#include "services/fleet/core/fleet_clients.h"
#include "services/fleet/core/fleet_explore.h"
#include "services/fleet/core/fleet_search.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/episode_store.h"

namespace losae::fleet {

struct FleetRobotConfig {
  std::string name;
  std::string address;
};

struct FleetDeps {
  // One per robot, in the fleet's order, each with its name and orchestrator.
  std::vector<FleetRobotConfig> robots;
  std::vector<std::unique_ptr<RobotOrchestrator>> orchestrators;
  std::unique_ptr<orchestrator::ReasoningClient> reasoning;
  std::unique_ptr<orchestrator::EpisodeStore> store;
  runtime::AccessGate* gate = nullptr;  // none: every call admitted (tests)
};

class FleetServiceImpl final : public v1::FleetService::Service {
 public:
  FleetServiceImpl(FleetDeps deps, FleetSearchConfig config);
  ~FleetServiceImpl() override;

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
  grpc::Status ListRobots(grpc::ServerContext* context, const v1::ListRobotsRequest* request,
                          v1::ListRobotsResponse* response) override;
  grpc::Status Explore(grpc::ServerContext* context, const v1::ExploreRequest* request,
                       grpc::ServerWriter<v1::ExploreEvent>* writer) override;

 private:
  struct Active {
    std::mutex mu;
    std::condition_variable changed;
    v1::Episode snapshot;
    bool done = false;
    std::unique_ptr<FleetSearch> search;
    std::thread thread;
  };
  std::shared_ptr<Active> Running(const std::string& id);
  std::vector<FleetMember> Members();
  grpc::Status Follow(grpc::ServerContext* context, const std::shared_ptr<Active>& active,
                      grpc::ServerWriter<v1::EpisodeEvent>* writer, int64_t skip);

  FleetDeps deps_;
  const FleetSearchConfig config_;
  std::mutex mu_;  // guards active_
  std::shared_ptr<Active> active_;
};

}  // namespace losae::fleet

#endif  // LOSAE_SERVICES_FLEET_SERVICE_FLEET_SERVICE_H_
