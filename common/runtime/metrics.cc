#include "absl/strings/string_view.h"
#include "common/runtime/metrics.h"

#include <chrono>
#include <exception>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/logging/log.h"
#include "common/runtime/grpc_status.h"
#include "common/runtime/process_collector.h"
#include "google/protobuf/descriptor.h"
#include "prometheus/counter.h"
#include "prometheus/exposer.h"
#include "prometheus/family.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"

#ifndef LOSAE_VERSION
#define LOSAE_VERSION "dev"
#endif
#ifndef LOSAE_GIT_COMMIT
#define LOSAE_GIT_COMMIT "unknown"
#endif

namespace losae::runtime {

std::shared_ptr<prometheus::Registry> MetricsRegistry() {
  static auto* registry = new std::shared_ptr<prometheus::Registry>(
      std::make_shared<prometheus::Registry>());
  return *registry;
}

const std::vector<double>& HandlingSecondsBuckets() {
  static const auto* buckets = new std::vector<double>{
      0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120, 300, 600};
  return *buckets;
}

absl::StatusOr<std::unique_ptr<MetricsEndpoint>> MetricsEndpoint::Start(
    const std::string& bind_address, const std::string& service) {
  std::unique_ptr<MetricsEndpoint> endpoint(new MetricsEndpoint());
  try {
    endpoint->exposer_ = std::make_unique<prometheus::Exposer>(bind_address);
  } catch (const std::exception& e) {
    return absl::UnavailableError(
        absl::StrCat("cannot serve /metrics on ", bind_address, ": ", e.what()));
  }
  std::vector<int> ports = endpoint->exposer_->GetListeningPorts();
  endpoint->port_ = ports.empty() ? 0 : ports.front();

  std::shared_ptr<prometheus::Registry> registry = MetricsRegistry();
  static bool build_info_added = false;
  if (!build_info_added) {
    build_info_added = true;
    prometheus::BuildGauge()
        .Name("losae_build_info")
        .Help("Build of the running binary; the value is always 1.")
        .Register(*registry)
        .Add({{"service", service}, {"version", LOSAE_VERSION}, {"commit", LOSAE_GIT_COMMIT}})
        .Set(1);
  }
  static auto* process = new std::shared_ptr<ProcessCollector>(std::make_shared<ProcessCollector>());
  endpoint->exposer_->RegisterCollectable(registry);
  endpoint->exposer_->RegisterCollectable(*process);
  return endpoint;
}

MetricsEndpoint::~MetricsEndpoint() = default;

namespace {

using grpc::experimental::InterceptionHookPoints;
using grpc::experimental::ServerRpcInfo;

struct GrpcMetricFamilies {
  explicit GrpcMetricFamilies(prometheus::Registry& registry)
      : started(prometheus::BuildCounter()
                    .Name("grpc_server_started_total")
                    .Help("Total number of RPCs started on the server.")
                    .Register(registry)),
        handled(prometheus::BuildCounter()
                    .Name("grpc_server_handled_total")
                    .Help("Total number of RPCs completed on the server, regardless of success "
                          "or failure.")
                    .Register(registry)),
        msg_received(prometheus::BuildCounter()
                         .Name("grpc_server_msg_received_total")
                         .Help("Total number of RPC stream messages received on the server.")
                         .Register(registry)),
        msg_sent(prometheus::BuildCounter()
                     .Name("grpc_server_msg_sent_total")
                     .Help("Total number of gRPC stream messages sent by the server.")
                     .Register(registry)),
        handling_seconds(prometheus::BuildHistogram()
                             .Name("grpc_server_handling_seconds")
                             .Help("Histogram of response latency (seconds) of gRPC that had "
                                   "been application-level handled by the server.")
                             .Register(registry)) {}

  prometheus::Family<prometheus::Counter>& started;
  prometheus::Family<prometheus::Counter>& handled;
  prometheus::Family<prometheus::Counter>& msg_received;
  prometheus::Family<prometheus::Counter>& msg_sent;
  prometheus::Family<prometheus::Histogram>& handling_seconds;
};

absl::string_view RpcTypeName(ServerRpcInfo::Type type) {
  switch (type) {
    case ServerRpcInfo::Type::UNARY:
      return "unary";
    case ServerRpcInfo::Type::CLIENT_STREAMING:
      return "client_stream";
    case ServerRpcInfo::Type::SERVER_STREAMING:
      return "server_stream";
    case ServerRpcInfo::Type::BIDI_STREAMING:
      return "bidi_stream";
  }
  return "unary";
}

class MetricsInterceptor : public grpc::experimental::Interceptor {
 public:
  MetricsInterceptor(ServerRpcInfo* info, GrpcMetricFamilies* families)
      : families_(families), start_(std::chrono::steady_clock::now()) {
    // "/losae.v1.PlanningService/PlanSearch" → service and method.
    absl::string_view full = info->method() == nullptr ? "" : info->method();
    if (!full.empty() && full.front() == '/') full.remove_prefix(1);
    const size_t slash = full.find('/');
    labels_ = {{"grpc_type", std::string(RpcTypeName(info->type()))},
               {"grpc_service", std::string(full.substr(0, slash))},
               {"grpc_method",
                slash == absl::string_view::npos ? "" : std::string(full.substr(slash + 1))}};
    families_->started.Add(labels_).Increment();
  }

  ~MetricsInterceptor() override {
    // A call the client abandoned never reaches PRE_SEND_STATUS.
    if (!recorded_) Record(grpc::StatusCode::CANCELLED);
  }

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_MESSAGE)) {
      families_->msg_received.Add(labels_).Increment();
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_MESSAGE)) {
      families_->msg_sent.Add(labels_).Increment();
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      Record(methods->GetSendStatus().error_code());
    }
    methods->Proceed();
  }

 private:
  void Record(grpc::StatusCode code) {
    recorded_ = true;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    prometheus::Labels with_code = labels_;
    with_code.emplace("grpc_code", std::string(GrpcCodeName(code)));
    families_->handled.Add(with_code).Increment();
    families_->handling_seconds.Add(labels_, HandlingSecondsBuckets()).Observe(seconds);
    log::Debug("rpc", {{"method", labels_["grpc_method"]},
                       {"service_name", labels_["grpc_service"]},
                       {"code", GrpcCodeName(code)},
                       {"seconds", seconds}});
  }

  GrpcMetricFamilies* families_;
  std::chrono::steady_clock::time_point start_;
  prometheus::Labels labels_;
  bool recorded_ = false;
};

prometheus::Labels MethodLabels(const google::protobuf::MethodDescriptor& method) {
  ServerRpcInfo::Type type = ServerRpcInfo::Type::UNARY;
  if (method.client_streaming() && method.server_streaming()) {
    type = ServerRpcInfo::Type::BIDI_STREAMING;
  } else if (method.client_streaming()) {
    type = ServerRpcInfo::Type::CLIENT_STREAMING;
  } else if (method.server_streaming()) {
    type = ServerRpcInfo::Type::SERVER_STREAMING;
  }
  return {{"grpc_type", std::string(RpcTypeName(type))},
          {"grpc_service", method.service()->full_name()},
          {"grpc_method", method.name()}};
}

class MetricsInterceptorFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  MetricsInterceptorFactory(std::shared_ptr<prometheus::Registry> registry,
                            const std::vector<std::string>& services)
      : registry_(std::move(registry)), families_(*registry_) {
    for (const std::string& name : services) {
      const google::protobuf::ServiceDescriptor* service =
          google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(name);
      if (service == nullptr) continue;
      for (int m = 0; m < service->method_count(); ++m) {
        const prometheus::Labels labels = MethodLabels(*service->method(m));
        families_.started.Add(labels);
        for (int code = grpc::StatusCode::OK; code <= grpc::StatusCode::UNAUTHENTICATED; ++code) {
          prometheus::Labels with_code = labels;
          with_code.emplace("grpc_code",
                            std::string(GrpcCodeName(static_cast<grpc::StatusCode>(code))));
          families_.handled.Add(with_code);
        }
      }
    }
  }

  grpc::experimental::Interceptor* CreateServerInterceptor(ServerRpcInfo* info) override {
    return new MetricsInterceptor(info, &families_);
  }

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  GrpcMetricFamilies families_;
};

}  // namespace

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> NewMetricsInterceptorFactory(
    std::shared_ptr<prometheus::Registry> registry, const std::vector<std::string>& services) {
  return std::make_unique<MetricsInterceptorFactory>(std::move(registry), services);
}

}  // namespace losae::runtime
