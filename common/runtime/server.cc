#include "common/runtime/server.h"

#include <malloc.h>
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/logging/log.h"
#include "grpc/health/v1/health.pb.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/impl/server_builder_option.h"
#include "grpcpp/impl/server_builder_plugin.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"

namespace losae::runtime {
namespace {

sigset_t ShutdownSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

int ToMillis(absl::Duration d) { return static_cast<int>(absl::ToInt64Milliseconds(d)); }

absl::StatusOr<std::string> ReadPem(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read the ", what, " ", path));
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> Credentials(const ServerOptions& options) {
  if (options.tls_cert.empty()) return grpc::InsecureServerCredentials();
  absl::StatusOr<std::string> cert = ReadPem(options.tls_cert, "TLS certificate");
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadPem(options.tls_key, "TLS key");
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({*key, *cert});
  if (!options.tls_client_ca.empty()) {
    absl::StatusOr<std::string> ca = ReadPem(options.tls_client_ca, "client CA");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *ca;
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

}  // namespace

void BlockShutdownSignals() {
  sigset_t set = ShutdownSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

int WaitForShutdownSignal() {
  sigset_t set = ShutdownSignals();
  int signal_number = 0;
  while (sigwait(&set, &signal_number) != 0) {
  }
  return signal_number;
}

absl::Status ConfigureProcess(const ServerOptions& options) {
  log::SetServiceName(options.service_name);
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  log::SetMinLevel(*log::ParseLevel(options.log_level));
  return absl::OkStatus();
}

namespace {

// Linking gRPC's reflection library registers its plugin with every ServerBuilder in the process;
// this option takes it out again for a server that must not describe itself.
class WithoutReflection final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    const std::string reflection = grpc::reflection::ProtoServerReflectionPlugin().name();
    plugins->erase(std::remove_if(plugins->begin(), plugins->end(),
                                  [&](const std::unique_ptr<grpc::ServerBuilderPlugin>& plugin) {
                                    return plugin->name() == reflection;
                                  }),
                   plugins->end());
  }
};

// Camera frames are megabyte messages, several per second through each service. With glibc's
// defaults each one is a fresh mmap (or heap growth that is trimmed right after), so every frame
// page-faults its buffers in again — measured: that, not the work, dominated a simulated search.
// Keeping freed memory in the heap makes a frame's buffers reuse the last frame's pages.
void KeepFrameBuffersInHeap() {
#ifdef __GLIBC__
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    mallopt(M_TOP_PAD, 16 << 20);
    return true;
  }();
  (void)done;
#endif
}

}  // namespace

absl::StatusOr<std::unique_ptr<Server>> Server::Start(const ServerOptions& options,
                                                      std::vector<ServiceRegistration> services) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  KeepFrameBuffersInHeap();
  // Reflection describes services from protobuf's generated pool; gRPC's own health service is
  // built on upb, so the project's compiled health.proto must be linked in and registered.
  (void)grpc::health::v1::HealthCheckRequest::descriptor();

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  std::unique_ptr<Server> server(new Server());
  if (options.metrics_port >= 0) {
    absl::StatusOr<std::unique_ptr<MetricsEndpoint>> metrics = MetricsEndpoint::Start(
        absl::StrCat(options.bind, ":", options.metrics_port), options.service_name);
    if (!metrics.ok()) return metrics.status();
    server->metrics_ = *std::move(metrics);
  }

  grpc::ServerBuilder builder;
  if (!options.reflection) builder.SetOption(std::make_unique<WithoutReflection>());
  const std::string address = absl::StrCat(options.bind, ":", options.port);
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials = Credentials(options);
  if (!credentials.ok()) return credentials.status();
  builder.AddListeningPort(address, *credentials, &server->port_);
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, ToMillis(options.keepalive_time));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, ToMillis(options.keepalive_timeout));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  // A second instance on the same port is an operator's mistake to report, not to load-balance.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // Clients (the Spot SDK among them) ping every few seconds; do not count that as abuse.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 1000);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, 0);
  for (const ServiceRegistration& registration : services) {
    builder.RegisterService(registration.service);
    server->service_names_.push_back(registration.full_name);
  }
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(NewMetricsInterceptorFactory(MetricsRegistry(), server->service_names_));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));

  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || server->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", address, " (address in use or not available)"));
  }
  grpc::HealthCheckServiceInterface* health = server->server_->GetHealthCheckService();
  if (health != nullptr) {
    health->SetServingStatus("", true);
    for (const std::string& name : server->service_names_) health->SetServingStatus(name, true);
  }
  return server;
}

Server::~Server() {
  if (!shut_down_) Shutdown(absl::ZeroDuration());
}

int Server::metrics_port() const { return metrics_ == nullptr ? -1 : metrics_->port(); }

void Server::Shutdown(absl::Duration grace) {
  if (shut_down_) return;
  shut_down_ = true;
  if (server_ == nullptr) {  // Start failed before the gRPC server was built
    metrics_.reset();
    return;
  }
  if (grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService()) {
    // Every entry NOT_SERVING, and watchers are told before the listener closes.
    health->Shutdown();
  }
  const auto deadline =
      std::chrono::system_clock::now() + std::chrono::milliseconds(ToMillis(grace));
  server_->Shutdown(deadline);
  server_->Wait();
  metrics_.reset();
}

void Server::Wait() { server_->Wait(); }

int RunServer(const ServerOptions& options, std::vector<ServiceRegistration> services) {
  if (absl::Status status = ConfigureProcess(options); !status.ok()) {
    log::Error("invalid configuration", {{"error", status}});
    return 2;
  }
  absl::StatusOr<std::unique_ptr<Server>> server = Server::Start(options, std::move(services));
  if (!server.ok()) {
    log::Error("server failed to start", {{"error", server.status()}});
    return 1;
  }
  log::Info("listening", {{"bind", options.bind},
                          {"tls", !options.tls_cert.empty()},
                          {"mtls", !options.tls_client_ca.empty()},
                          {"port", (*server)->port()},
                          {"metrics_port", (*server)->metrics_port()}});
  const int signal_number = WaitForShutdownSignal();
  log::Info("shutting down", {{"signal", signal_number == SIGTERM ? "SIGTERM" : "SIGINT"},
                              {"grace_seconds", absl::ToDoubleSeconds(options.shutdown_grace)}});
  (*server)->Shutdown(options.shutdown_grace);
  log::Info("stopped");
  return 0;
}

}  // namespace losae::runtime
