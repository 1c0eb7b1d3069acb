#include "common/runtime/channel.h"

#include <fstream>
#include <iterator>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/client_interceptor.h"

namespace losae::runtime {
namespace {

absl::StatusOr<std::string> ReadFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read the ", what, " ", path));
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Adds "authorization: Bearer <token>" to every call of the channel.
class BearerToken final : public grpc::experimental::Interceptor {
 public:
  explicit BearerToken(const std::string* header) : header_(header) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->insert({"authorization", *header_});
    }
    methods->Proceed();
  }

 private:
  const std::string* header_;
};

class BearerTokenFactory final : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenFactory(std::string token) : header_(absl::StrCat("Bearer ", token)) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo*) override {
    return new BearerToken(&header_);
  }

 private:
  std::string header_;
};

}  // namespace

absl::Status ChannelOptions::Validate() const {
  if (address.empty()) return absl::InvalidArgumentError("no address to connect to");
  if (tls_cert.empty() != tls_key.empty()) {
    return absl::InvalidArgumentError("a client certificate needs its key (tls_cert with tls_key)");
  }
  if (!tls_cert.empty() && tls_ca.empty()) {
    return absl::InvalidArgumentError(
        "a client certificate needs TLS: give the server's CA (tls_ca)");
  }
  if (max_message_bytes <= 0) return absl::InvalidArgumentError("max_message_bytes must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const ChannelOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!options.tls_ca.empty()) {
    grpc::SslCredentialsOptions ssl;
    absl::StatusOr<std::string> ca = ReadFile(options.tls_ca, "CA certificate");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *std::move(ca);
    if (!options.tls_cert.empty()) {
      absl::StatusOr<std::string> cert = ReadFile(options.tls_cert, "client certificate");
      if (!cert.ok()) return cert.status();
      absl::StatusOr<std::string> key = ReadFile(options.tls_key, "client key");
      if (!key.ok()) return key.status();
      ssl.pem_cert_chain = *std::move(cert);
      ssl.pem_private_key = *std::move(key);
    }
    credentials = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options.max_message_bytes);
  args.SetMaxSendMessageSize(options.max_message_bytes);
  // A service that restarts is back within seconds: reconnect soon (gRPC's default backoff grows
  // to 120 s, and callers failed for a while after the service was up again).
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 200);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 200);
  if (options.token_file.empty()) {
    return grpc::CreateCustomChannel(options.address, credentials, args);
  }
  absl::StatusOr<std::string> token = ReadFile(options.token_file, "token file");
  if (!token.ok()) return token.status();
  const std::string trimmed(absl::StripAsciiWhitespace(*token));
  if (trimmed.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the token file ", options.token_file, " is empty"));
  }
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<BearerTokenFactory>(trimmed));
  return grpc::experimental::CreateCustomChannelWithInterceptors(options.address, credentials, args,
                                                                 std::move(interceptors));
}

void AddChannelFlags(config::FlagSet& flags, const std::string& prefix, ChannelOptions* options,
                     bool with_token) {
  flags.AddString(prefix + "tls_ca", &options->tls_ca,
                  "PEM CA of the server's certificate: connect with TLS (empty: plaintext)");
  flags.AddString(prefix + "tls_cert", &options->tls_cert,
                  "PEM client certificate, for mutual TLS (with --" + prefix + "tls_key)");
  flags.AddString(prefix + "tls_key", &options->tls_key, "PEM key of the client certificate");
  if (with_token) {
    flags.AddString(prefix + "token_file", &options->token_file,
                    "file holding the bearer token the server requires (empty: none sent)");
  }
}

}  // namespace losae::runtime
