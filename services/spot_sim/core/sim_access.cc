#include "services/spot_sim/core/sim_access.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"

namespace losae::sim {

SimAccess::SimAccess(SimAccessConfig config)
    : config_(std::move(config)),
      rng_(config.seed ^ 0x746f6b656eULL),
      lease_epoch_(absl::StrCat("sim-epoch-", absl::ToUnixMicros(absl::Now()))) {}

absl::StatusOr<std::string> SimAccess::Login(const std::string& username,
                                             const std::string& password) {
  std::lock_guard<std::mutex> lock(mu_);
  if (username != config_.username || password != config_.password) {
    return absl::UnauthenticatedError("invalid username or password");
  }
  const std::string token = absl::StrFormat("sim-%016x%016x", rng_(), rng_());
  tokens_[token] = absl::Now() + config_.token_lifetime;
  return token;
}

absl::StatusOr<std::string> SimAccess::Refresh(const std::string& token) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = tokens_.find(token);
    if (it == tokens_.end() || it->second < absl::Now()) {
      return absl::UnauthenticatedError("invalid or expired token");
    }
  }
  return Login(config_.username, config_.password);
}

bool SimAccess::TokenValid(const std::string& token) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = tokens_.find(token);
  return it != tokens_.end() && it->second >= absl::Now();
}

absl::StatusOr<SimLease> SimAccess::AcquireLease(const std::string& resource,
                                                 const std::string& client, bool take) {
  std::lock_guard<std::mutex> lock(mu_);
  if (resource != "body") {
    return absl::InvalidArgumentError(absl::StrCat("unknown lease resource \"", resource, "\""));
  }
  const absl::Time now = absl::Now();
  if (lease_.has_value() && now - lease_retained_ > config_.lease_timeout) lease_.reset();
  // As the robot's lease service: an active lease held by another client is refused (TakeLease
  // takes it anyway); one epoch for the service's lifetime, every new lease a higher sequence.
  if (lease_.has_value() && !take && lease_->owner != client) {
    return absl::AlreadyExistsError(absl::StrCat("the body lease is held by ", lease_->owner));
  }
  SimLease lease;
  lease.resource = resource;
  lease.epoch = lease_epoch_;
  lease.sequence = {++lease_sequence_};
  lease.owner = client;
  lease_ = lease;
  lease_retained_ = now;
  return lease;
}

LeaseCheck SimAccess::CheckLease(const SimLease& lease) {
  std::lock_guard<std::mutex> lock(mu_);
  if (lease.resource != "body" || lease.sequence.empty()) return LeaseCheck::kInvalid;
  const absl::Time now = absl::Now();
  if (lease_.has_value() && now - lease_retained_ > config_.lease_timeout) lease_.reset();
  if (!lease_.has_value()) return LeaseCheck::kRevoked;
  if (lease.epoch != lease_->epoch) return LeaseCheck::kWrongEpoch;
  if (lease.sequence.front() < lease_->sequence.front()) return LeaseCheck::kOlder;
  lease_retained_ = now;  // using the lease keeps it fresh
  return LeaseCheck::kOk;
}

LeaseCheck SimAccess::RetainLease(const SimLease& lease) { return CheckLease(lease); }

LeaseCheck SimAccess::ReturnLease(const SimLease& lease) {
  const LeaseCheck check = CheckLease(lease);
  if (check == LeaseCheck::kOk) {
    std::lock_guard<std::mutex> lock(mu_);
    lease_.reset();
  }
  return check;
}

std::optional<SimLease> SimAccess::current_lease() {
  std::lock_guard<std::mutex> lock(mu_);
  return lease_;
}

void SimAccess::RevokeLease() {
  std::lock_guard<std::mutex> lock(mu_);
  lease_.reset();
}

void SimAccess::Forget() {
  std::lock_guard<std::mutex> lock(mu_);
  lease_.reset();
  tokens_.clear();
}

}  // namespace losae::sim
