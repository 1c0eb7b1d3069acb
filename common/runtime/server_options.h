// Settings every LOSAE server shares, bound to the common flags.
#ifndef LOSAE_COMMON_RUNTIME_SERVER_OPTIONS_H_
#define LOSAE_COMMON_RUNTIME_SERVER_OPTIONS_H_

#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "common/config/flags.h"

namespace losae::runtime {

struct ServerOptions {
  // Name used in logs, metrics and the default health entry ("planning").
  std::string service_name;
  // 0 = pick a free port (tests); the chosen port is logged.
  int port = 0;
  // -1 = no metrics endpoint; 0 = pick a free port.
  int metrics_port = -1;
  // Containers set 0.0.0.0.
  std::string bind = "127.0.0.1";
  std::string log_level = "info";
  // In-flight calls get this long after SIGTERM/SIGINT before they are cancelled.
  absl::Duration shutdown_grace = absl::Seconds(10);
  int max_message_bytes = 64 * 1024 * 1024;
  absl::Duration keepalive_time = absl::Seconds(30);
  absl::Duration keepalive_timeout = absl::Seconds(10);
  // TLS: PEM files of the server's certificate chain and key; with a client CA, clients must
  // present a certificate it signed (mutual TLS). Empty: plaintext.
  std::string tls_cert;
  std::string tls_key;
  std::string tls_client_ca;
  // gRPC server reflection (grpcurl lists and describes the services without .proto files).
  bool reflection = true;

  absl::Status Validate() const;
};

ServerOptions DefaultServerOptions(std::string service_name, int port, int metrics_port);

// --port, --metrics_port, --bind, --log_level, --shutdown_grace, --max_message_bytes.
void AddServerFlags(config::FlagSet& flags, ServerOptions* options);

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_SERVER_OPTIONS_H_
