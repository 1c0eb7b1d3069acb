// Prometheus metrics: one registry per process, an HTTP /metrics endpoint, and a gRPC server
// interceptor exporting the go-grpc-prometheus metric names.
#ifndef LOSAE_COMMON_RUNTIME_METRICS_H_
#define LOSAE_COMMON_RUNTIME_METRICS_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "grpcpp/support/server_interceptor.h"
#include "prometheus/registry.h"

namespace prometheus {
class Exposer;
}

namespace losae::runtime {

// The process-wide registry; services add their own metric families to it.
std::shared_ptr<prometheus::Registry> MetricsRegistry();

// Serves /metrics for the process registry, process metrics and build info.
class MetricsEndpoint {
 public:
  // bind_address "127.0.0.1:9104"; port 0 picks a free port.
  static absl::StatusOr<std::unique_ptr<MetricsEndpoint>> Start(const std::string& bind_address,
                                                                const std::string& service);
  ~MetricsEndpoint();
  int port() const { return port_; }

 private:
  MetricsEndpoint() = default;
  std::unique_ptr<prometheus::Exposer> exposer_;
  int port_ = 0;
};

// Creates one interceptor per call recording grpc_server_started_total, grpc_server_handled_total,
// grpc_server_handling_seconds and the message counters. Every method of `services` (full names
// of generated services) has its started series and a handled series for every status code from
// the start, at 0: a rate or increase() over the first burst of errors then sees it (a series
// born at its first value shows no increase for that value).
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> NewMetricsInterceptorFactory(
    std::shared_ptr<prometheus::Registry> registry, const std::vector<std::string>& services = {});

// Upper bounds of grpc_server_handling_seconds: from 5 ms to 600 s (a whole search episode).
const std::vector<double>& HandlingSecondsBuckets();

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_METRICS_H_
