// Client channels to LOSAE services: plaintext or TLS (verifying the server against a CA), with an
// optional client certificate for mutual TLS and an optional bearer token sent with every call.
#ifndef LOSAE_COMMON_RUNTIME_CHANNEL_H_
#define LOSAE_COMMON_RUNTIME_CHANNEL_H_

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/config/flags.h"

namespace grpc {
class Channel;
}

namespace losae::runtime {

struct ChannelOptions {
  std::string address;
  // PEM CA that signed the server's certificate; set: TLS. Empty: plaintext.
  std::string tls_ca;
  // PEM client certificate and key, for servers that require mutual TLS.
  std::string tls_cert;
  std::string tls_key;
  // A file holding the bearer token the server requires; the token itself is never a flag, so it
  // stays out of process listings and shell history.
  std::string token_file;
  int max_message_bytes = 64 * 1024 * 1024;

  absl::Status Validate() const;
};

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const ChannelOptions& options);

// --<prefix>tls_ca, --<prefix>tls_cert, --<prefix>tls_key and, with `with_token`,
// --<prefix>token_file (the address stays the caller's flag).
void AddChannelFlags(config::FlagSet& flags, const std::string& prefix, ChannelOptions* options,
                     bool with_token = false);

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_CHANNEL_H_
