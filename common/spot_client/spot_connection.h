// What every per-service Spot client shares: one channel per authority (SPOT_API.md §1.1), the
// bearer token, the directory's authorities, and the one decorator each RPC goes through — request
// header filled, token attached, deadline set, transport and response-header errors mapped to the
// robot error vocabulary. Internal to common/spot_client; callers use robot.h.
#ifndef LOSAE_COMMON_SPOT_CLIENT_SPOT_CONNECTION_H_
#define LOSAE_COMMON_SPOT_CLIENT_SPOT_CONNECTION_H_

#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "bosdyn/api/header.pb.h"
#include "common/spot_client/robot.h"
#include "common/spot_client/spot_errors.h"
#include "google/protobuf/util/time_util.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"

namespace losae::spot {

class SpotConnection {
 public:
  // Reads the root CA when TLS is configured.
  static absl::StatusOr<std::unique_ptr<SpotConnection>> Open(const RobotConfig& config);

  const RobotConfig& config() const { return config_; }

  void SetToken(std::string token);
  std::string Token();
  // Learns each service's authority from the robot's directory.
  absl::Status SyncDirectory();

  // One RPC of `service` ("graph-nav-service", "lease", ...): header, token (unless !with_token),
  // deadline, and both the transport status and the response header's CommonError checked.
  template <typename Stub, typename Request, typename Response>
  absl::Status Call(const std::string& service,
                    grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*),
                    const char* name, Request request, Response* response, bool with_token = true) {
    bosdyn::api::RequestHeader* header = request.mutable_header();
    header->set_client_name(config_.client_name);
    *header->mutable_request_timestamp() =
        google::protobuf::util::TimeUtil::NanosecondsToTimestamp(absl::ToUnixNanos(absl::Now()));
    Stub stub(Channel(service));
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + config_.rpc_timeout));
    if (with_token) context.AddMetadata("authorization", absl::StrCat("Bearer ", Token()));
    const grpc::Status status = (stub.*method)(&context, request, response);
    const std::string operation = absl::StrCat(service, ".", name);
    if (!status.ok()) return FromTransport(status, operation);
    return FromCommonError(response->header().error(), operation);
  }

 private:
  explicit SpotConnection(RobotConfig config) : config_(std::move(config)) {}
  std::shared_ptr<grpc::Channel> Channel(const std::string& service);

  const RobotConfig config_;
  std::string root_ca_;
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<grpc::Channel>> channels_;
  std::map<std::string, std::string> authorities_;
  std::string token_;
};

// Runs `work` every `period` on its own thread until Stop(); Start() and Stop() may be called any
// number of times (a second Start() restarts the thread).
class PeriodicTask {
 public:
  PeriodicTask() = default;
  PeriodicTask(const PeriodicTask&) = delete;
  PeriodicTask& operator=(const PeriodicTask&) = delete;
  ~PeriodicTask() { Stop(); }

  void Start(absl::Duration period, std::function<void()> work);
  void Stop();

 private:
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
};

// Polls `check` every poll period until it says done, fails, or `timeout` passes.
absl::Status PollUntil(const std::function<absl::StatusOr<bool>()>& check, absl::Duration timeout,
                       absl::Duration poll_period, absl::string_view what);

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_SPOT_CONNECTION_H_
