// losae-health-probe --addr HOST:PORT [--service NAME] [--timeout 2s]
// Exit 0 only if the gRPC health service reports SERVING; what docker healthchecks and scripts use.
#include <cstdio>
#include <string>

#include "absl/time/time.h"
#include "common/config/flags.h"
#include "common/runtime/channel.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"

int main(int argc, char** argv) {
  losae::runtime::ChannelOptions channel_options;
  std::string& addr = channel_options.address;
  std::string service;
  absl::Duration timeout = absl::Seconds(2);
  losae::config::FlagSet flags("losae-health-probe",
                               "Exit 0 only if the server's gRPC health check says SERVING.");
  flags.AddString("addr", &addr, "HOST:PORT of the server");
  flags.AddString("service", &service, "service name to check (empty = the whole server)");
  flags.AddDuration("timeout", &timeout, "deadline of the check");
  // In a container these read the service's own LOSAE_TLS_CERT/LOSAE_TLS_KEY, so the probe passes
  // a mutual-TLS check with the service's certificate.
  losae::runtime::AddChannelFlags(flags, "", &channel_options);
  losae::config::ParseOrExit(flags, argc, argv);
  if (addr.empty()) {
    std::fputs("losae-health-probe: --addr HOST:PORT is required\n", stderr);
    return 2;
  }

  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
      losae::runtime::MakeChannel(channel_options);
  if (!channel.ok()) {
    std::fprintf(stderr, "losae-health-probe: %s\n",
                 std::string(channel.status().message()).c_str());
    return 2;
  }
  auto stub = grpc::health::v1::Health::NewStub(*channel);
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + timeout));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  grpc::Status status = stub->Check(&context, request, &response);
  const std::string shown = service.empty() ? "(server)" : service;
  if (!status.ok()) {
    std::fprintf(stderr, "%s %s: %s\n", addr.c_str(), shown.c_str(),
                 status.error_message().c_str());
    return 1;
  }
  const std::string state =
      grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status());
  std::printf("%s %s: %s\n", addr.c_str(), shown.c_str(), state.c_str());
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? 0 : 1;
}
