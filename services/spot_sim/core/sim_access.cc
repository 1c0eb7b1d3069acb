#include "services/spot_sim/core/sim_access.h"

#include <algorithm>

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

const std::vector<LeaseResourceNode>& LeaseResourceTree() {
  static const auto* tree = new std::vector<LeaseResourceNode>{
      {"body", ""}, {"mobility", "body"}, {"full-arm", "body"},
      {"arm", "full-arm"}, {"gripper", "full-arm"}};
  return *tree;
}

namespace {

bool KnownResource(const std::string& resource) {
  for (const LeaseResourceNode& node : LeaseResourceTree())
    if (node.resource == resource) return true;
  return false;
}

// The leaves of `resource`'s subtree (itself, when a leaf).
std::vector<std::string> LeavesUnder(const std::string& resource) {
  std::vector<std::string> leaves;
  for (const LeaseResourceNode& node : LeaseResourceTree()) {
    bool has_child = false;
    for (const LeaseResourceNode& child : LeaseResourceTree())
      has_child |= child.parent == node.resource;
    if (has_child) continue;
    for (std::string at = node.resource; !at.empty();) {
      if (at == resource) {
        leaves.push_back(node.resource);
        break;
      }
      std::string parent;
      for (const LeaseResourceNode& n : LeaseResourceTree())
        if (n.resource == at) parent = n.parent;
      at = parent;
    }
  }
  return leaves;
}

// BD's Lease.compare on sequences of one epoch: the first differing number decides; on a common
// prefix, the longer (a sub-lease) is newer.
bool Older(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  const size_t common = std::min(a.size(), b.size());
  for (size_t i = 0; i < common; ++i) {
    if (a[i] != b[i]) return a[i] < b[i];
  }
  return a.size() < b.size();
}

}  // namespace

absl::StatusOr<SimLease> SimAccess::AcquireLease(const std::string& resource,
                                                 const std::string& client, bool take) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!KnownResource(resource)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "unknown lease resource \"", resource, "\" (body, mobility, full-arm, arm, gripper)"));
  }
  const absl::Time now = absl::Now();
  const std::vector<std::string> leaves = LeavesUnder(resource);
  // As the robot's lease service: a fresh lease held by anyone — its own holder included — on any
  // part is refused (TakeLease takes it anyway); a stale one may be acquired.
  if (!take) {
    for (const std::string& leaf : leaves) {
      const Leaf& held = leaves_[leaf];
      if (held.owner.has_value() && now - held.retained <= config_.lease_timeout) {
        return absl::AlreadyExistsError(
            absl::StrCat("the ", leaf, " lease is held by ", held.owner->owner));
      }
    }
  }
  SimLease lease;
  lease.resource = resource;
  lease.epoch = lease_epoch_;
  lease.sequence = {++lease_sequence_};
  lease.owner = client;
  for (const std::string& leaf : leaves) leaves_[leaf] = {lease, now, lease.sequence};
  return lease;
}

LeaseCheck SimAccess::CheckLease(const SimLease& lease) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!KnownResource(lease.resource) || lease.sequence.empty()) return LeaseCheck::kInvalid;
  if (lease.epoch != lease_epoch_) return LeaseCheck::kWrongEpoch;
  const std::vector<std::string> leaves = LeavesUnder(lease.resource);
  for (const std::string& leaf : leaves) {
    const Leaf& held = leaves_[leaf];
    if (!held.owner.has_value()) {
      // Returned or revoked: a newer root number than any issued is invalid, an old one revoked.
      return lease.sequence.front() > lease_sequence_ ? LeaseCheck::kInvalid
                                                      : LeaseCheck::kRevoked;
    }
    if (lease.sequence.front() > held.owner->sequence.front()) return LeaseCheck::kInvalid;
    if (Older(lease.sequence, held.latest)) return LeaseCheck::kOlder;
  }
  // Using the lease keeps it fresh, and it is now the latest on every leaf it covers.
  const absl::Time now = absl::Now();
  for (const std::string& leaf : leaves) {
    Leaf& held = leaves_[leaf];
    held.retained = now;
    held.latest = lease.sequence;
  }
  return LeaseCheck::kOk;
}

LeaseCheck SimAccess::RetainLease(const SimLease& lease) { return CheckLease(lease); }

LeaseCheck SimAccess::ReturnLease(const SimLease& lease) {
  const LeaseCheck check = CheckLease(lease);
  if (check == LeaseCheck::kOk) {
    std::lock_guard<std::mutex> lock(mu_);
    for (const std::string& leaf : LeavesUnder(lease.resource)) leaves_[leaf].owner.reset();
  }
  return check;
}

std::optional<SimLease> SimAccess::current_lease() {
  std::lock_guard<std::mutex> lock(mu_);
  std::optional<SimLease> body;
  for (const std::string& leaf : LeavesUnder("body")) {
    const Leaf& held = leaves_[leaf];
    if (!held.owner.has_value()) return std::nullopt;
    if (!body.has_value() || body->sequence.front() < held.owner->sequence.front())
      body = held.owner;
  }
  return body;
}

std::vector<SimAccess::ResourceLease> SimAccess::ListLeases() {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = absl::Now();
  std::vector<ResourceLease> out;
  for (const LeaseResourceNode& node : LeaseResourceTree()) {
    ResourceLease entry{node.resource, std::nullopt, false};
    // A parent has a lease of its own only while one lease owns all its leaves.
    std::optional<SimLease> common;
    bool one_owner = true;
    bool stale = false;
    for (const std::string& leaf : LeavesUnder(node.resource)) {
      const Leaf& held = leaves_[leaf];
      if (!held.owner.has_value() ||
          (common.has_value() && common->sequence != held.owner->sequence)) {
        one_owner = false;
        break;
      }
      common = held.owner;
      stale |= now - held.retained > config_.lease_timeout;
    }
    if (one_owner && common.has_value()) {
      entry.lease = *common;
      entry.lease->resource = node.resource;
      entry.stale = stale;
    }
    out.push_back(std::move(entry));
  }
  return out;
}

void SimAccess::RevokeLease() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [name, leaf] : leaves_) leaf.owner.reset();
}

void SimAccess::Forget() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [name, leaf] : leaves_) leaf.owner.reset();
  tokens_.clear();
}

}  // namespace losae::sim
