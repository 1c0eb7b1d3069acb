#include "common/spot_client/spot_connection.h"

#include <fstream>
#include <iterator>

#include "bosdyn/api/directory.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/channel_arguments.h"

namespace losae::spot {

namespace api = bosdyn::api;

absl::StatusOr<std::unique_ptr<SpotConnection>> SpotConnection::Open(const RobotConfig& config) {
  if (absl::Status status = config.Validate(); !status.ok()) return status;
  std::unique_ptr<SpotConnection> connection(new SpotConnection(config));
  if (config.tls) {
    std::ifstream in(config.root_ca_path);
    if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", config.root_ca_path));
    connection->root_ca_.assign(std::istreambuf_iterator<char>(in),
                                std::istreambuf_iterator<char>());
  }
  return connection;
}

void SpotConnection::SetToken(std::string token) {
  std::lock_guard<std::mutex> lock(mu_);
  token_ = std::move(token);
}

std::string SpotConnection::Token() {
  std::lock_guard<std::mutex> lock(mu_);
  return token_;
}

absl::Status SpotConnection::SyncDirectory() {
  api::ListServiceEntriesResponse response;
  if (absl::Status status = Call("directory", &api::DirectoryService::Stub::ListServiceEntries,
                                 "ListServiceEntries", api::ListServiceEntriesRequest(), &response);
      !status.ok()) {
    return status;
  }
  std::lock_guard<std::mutex> lock(mu_);
  for (const api::ServiceEntry& entry : response.service_entries()) {
    std::string authority = entry.authority();
    if (authority.find('.') == std::string::npos) authority += ".spot.robot";
    authorities_[entry.name()] = authority;
  }
  return absl::OkStatus();
}

std::shared_ptr<grpc::Channel> SpotConnection::Channel(const std::string& service) {
  std::lock_guard<std::mutex> lock(mu_);
  std::string authority = "api.spot.robot";
  if (service == "auth") {
    authority = "auth.spot.robot";
  } else if (service == "robot-id") {
    authority = "id.spot.robot";
  } else if (auto it = authorities_.find(service); it != authorities_.end()) {
    authority = it->second;
  }
  auto it = channels_.find(authority);
  if (it != channels_.end()) return it->second;
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(100 << 20);
  args.SetMaxSendMessageSize(100 << 20);
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 5000);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (config_.tls) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = root_ca_;
    credentials = grpc::SslCredentials(ssl);
    // Sets both the TLS name check and :authority (SPOT_API.md §1.1).
    args.SetSslTargetNameOverride(authority);
  } else {
    credentials = grpc::InsecureChannelCredentials();
    args.SetString(GRPC_ARG_DEFAULT_AUTHORITY, authority);
  }
  auto channel = grpc::CreateCustomChannel(config_.address, credentials, args);
  channels_[authority] = channel;
  return channel;
}

void PeriodicTask::Start(absl::Duration period, std::function<void()> work) {
  Stop();
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = false;
  }
  thread_ = std::thread([this, period, work = std::move(work)] {
    std::unique_lock<std::mutex> lock(mu_);
    while (!cv_.wait_for(lock, absl::ToChronoMilliseconds(period), [this] { return stop_; })) {
      lock.unlock();
      work();
      lock.lock();
    }
  });
}

void PeriodicTask::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

absl::Status PollUntil(const std::function<absl::StatusOr<bool>()>& check, absl::Duration timeout,
                       absl::Duration poll_period, absl::string_view what) {
  const absl::Time deadline = absl::Now() + timeout;
  while (absl::Now() < deadline) {
    absl::StatusOr<bool> done = check();
    if (!done.ok()) return done.status();
    if (*done) return absl::OkStatus();
    absl::SleepFor(poll_period);
  }
  return MakeRobotError(RobotError::kTimeout, absl::StrCat(what, " did not finish in time"));
}

}  // namespace losae::spot
