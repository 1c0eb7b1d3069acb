#include "common/runtime/server_options.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "common/logging/log.h"

namespace losae::runtime {

absl::Status ServerOptions::Validate() const {
  if (service_name.empty()) return absl::InvalidArgumentError("service_name must be set");
  if (port < 0 || port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("--port ", port, " is outside 0..65535"));
  }
  if (metrics_port < -1 || metrics_port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("--metrics_port ", metrics_port, " is outside -1..65535 (-1 disables)"));
  }
  if (bind.empty()) return absl::InvalidArgumentError("--bind must not be empty");
  absl::StatusOr<log::Level> level = log::ParseLevel(log_level);
  if (!level.ok()) return level.status();
  if (shutdown_grace < absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--shutdown_grace must not be negative");
  }
  if (max_message_bytes < 1024) {
    return absl::InvalidArgumentError("--max_message_bytes must be at least 1024");
  }
  if (tls_cert.empty() != tls_key.empty()) {
    return absl::InvalidArgumentError("--tls_cert and --tls_key go together");
  }
  if (!tls_client_ca.empty() && tls_cert.empty()) {
    return absl::InvalidArgumentError("--tls_client_ca needs --tls_cert and --tls_key");
  }
  if (keepalive_time <= absl::ZeroDuration() || keepalive_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("keepalive durations must be positive");
  }
  return absl::OkStatus();
}

ServerOptions DefaultServerOptions(std::string service_name, int port, int metrics_port) {
  ServerOptions options;
  options.service_name = std::move(service_name);
  options.port = port;
  options.metrics_port = metrics_port;
  return options;
}

void AddServerFlags(config::FlagSet& flags, ServerOptions* options) {
  flags.AddInt("port", &options->port, "gRPC port (0 = any free port)");
  flags.AddInt("metrics_port", &options->metrics_port,
               "Prometheus /metrics port (0 = any free port, -1 = off)");
  flags.AddString("bind", &options->bind, "address to listen on (0.0.0.0 in containers)");
  flags.AddString("log_level", &options->log_level, "debug, info, warning or error");
  flags.AddDuration("shutdown_grace", &options->shutdown_grace,
                    "time in-flight calls get after SIGTERM/SIGINT");
  flags.AddInt("max_message_bytes", &options->max_message_bytes,
               "largest gRPC message accepted or sent");
  flags.AddString("tls_cert", &options->tls_cert,
                  "PEM certificate chain: serve TLS (empty: plaintext)");
  flags.AddString("tls_key", &options->tls_key, "PEM private key of --tls_cert");
  flags.AddString("tls_client_ca", &options->tls_client_ca,
                  "PEM CA that client certificates must chain to (mutual TLS)");
  flags.AddBool("reflection", &options->reflection,
                "serve gRPC reflection (grpcurl without .proto files)");
}

}  // namespace losae::runtime
