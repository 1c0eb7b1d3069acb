// What the fleet calls: each robot's orchestrator, behind a small interface (a gRPC default;
// tests run real orchestrators or fakes of this).
#ifndef LOSAE_SERVICES_FLEET_CORE_FLEET_CLIENTS_H_
#define LOSAE_SERVICES_FLEET_CORE_FLEET_CLIENTS_H_

#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/runtime/channel.h"
#include "losae/v1/orchestrator.pb.h"

namespace losae::fleet {

// Stops a streaming call from another thread: Abort before the call began aborts it as it
// begins.
class StreamAbort {
 public:
  void Set(std::function<void()> abort);
  void Clear();
  void Abort();

 private:
  std::mutex mu_;
  std::function<void()> abort_;
  bool aborted_ = false;
};

class RobotOrchestrator {
 public:
  virtual ~RobotOrchestrator() = default;
  virtual absl::StatusOr<v1::ResolveTargetResponse> ResolveTarget(const std::string& text) = 0;
  virtual absl::StatusOr<v1::GetFarmResponse> GetFarm() = 0;
  virtual absl::StatusOr<v1::GetRobotStatusResponse> RobotStatus(bool connect) = 0;
  // Runs one episode on the robot: each event of its stream to `on_event`, until the stream
  // ends (OK once the episode has ended; the refusal or the broken stream's error otherwise).
  virtual absl::Status FindObject(const v1::FindObjectRequest& request,
                                  const std::function<void(const v1::EpisodeEvent&)>& on_event,
                                  StreamAbort* abort) = 0;
  // Runs one exploration on the robot, each event to `on_event`, until its stream ends.
  virtual absl::Status Explore(const v1::ExploreRequest& request,
                               const std::function<void(const v1::ExploreEvent&)>& on_event,
                               StreamAbort* abort) = 0;
  virtual absl::StatusOr<v1::Episode> GetEpisode(const std::string& id) = 0;
  virtual absl::Status CancelEpisode(const std::string& id) = 0;
};

struct OrchestratorClientConfig {
  runtime::ChannelOptions channel;  // address, TLS, the token the orchestrator asks for
  absl::Duration deadline = absl::Seconds(20);  // unary calls
  // A unary call (each is idempotent) is tried this many times on UNAVAILABLE — a farm network
  // that drops for a moment, an orchestrator restarting — with doubling backoff from
  // first_backoff, before the robot counts as unreachable. Streams are not: a FindObject tried
  // twice would be two episodes.
  int attempts = 3;
  absl::Duration first_backoff = absl::Milliseconds(200);
  // Taking a robot (GetRobotStatus with connect) powers it on and localizes it.
  absl::Duration connect_deadline = absl::Seconds(90);
  // A FindObject or Explore stream ends by then at the latest (the orchestrator's
  // --episode_deadline; an exploration of a large farm).
  absl::Duration episode_deadline = absl::Minutes(60);
  absl::Duration exploration_deadline = absl::Hours(4);
};

absl::StatusOr<std::unique_ptr<RobotOrchestrator>> MakeGrpcRobotOrchestrator(
    const OrchestratorClientConfig& config);

}  // namespace losae::fleet

#endif  // LOSAE_SERVICES_FLEET_CORE_FLEET_CLIENTS_H_
