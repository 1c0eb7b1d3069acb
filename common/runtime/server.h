// The bootstrap every server main.cc uses: gRPC server with health, reflection, metrics interceptor,
// keepalive and message limits; /metrics endpoint; graceful shutdown on SIGTERM/SIGINT.
#ifndef LOSAE_COMMON_RUNTIME_SERVER_H_
#define LOSAE_COMMON_RUNTIME_SERVER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/runtime/metrics.h"
#include "common/runtime/server_options.h"
#include "grpcpp/server.h"
#include "grpcpp/support/status.h"

namespace losae::runtime {

// Blocks SIGTERM and SIGINT in the calling thread and every thread it starts later, so that only
// WaitForShutdownSignal receives them. Call first thing in main.
void BlockShutdownSignals();
// Waits for SIGTERM or SIGINT (blocked beforehand) and returns its number.
int WaitForShutdownSignal();

// A service implementation (not owned) with its full name for the health service.
struct ServiceRegistration {
  grpc::Service* service;
  std::string full_name;
};

// ServiceOf<losae::v1::PlanningService>(&impl).
template <typename GeneratedService, typename Impl>
ServiceRegistration ServiceOf(Impl* impl) {
  return {impl, GeneratedService::service_full_name()};
}

class Server {
 public:
  // Starts serving `services` (they must outlive the server). Each service's full name is marked
  // SERVING in the health service, as is "" (the whole server).
  static absl::StatusOr<std::unique_ptr<Server>> Start(const ServerOptions& options,
                                                       std::vector<ServiceRegistration> services);
  ~Server();

  int port() const { return port_; }
  // -1 when metrics are off.
  int metrics_port() const;

  // Health → NOT_SERVING, then in-flight calls get `grace` before they are cancelled.
  void Shutdown(absl::Duration grace);
  void Wait();

 private:
  Server() = default;

  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<MetricsEndpoint> metrics_;
  std::vector<std::string> service_names_;
  int port_ = 0;
  bool shut_down_ = false;
};

// Start, log where it listens, wait for SIGTERM/SIGINT, shut down gracefully. The exit code for main.
int RunServer(const ServerOptions& options, std::vector<ServiceRegistration> services);

// Applies --log_level and the service name to logging; returns the validation error, if any.
absl::Status ConfigureProcess(const ServerOptions& options);

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_SERVER_H_
