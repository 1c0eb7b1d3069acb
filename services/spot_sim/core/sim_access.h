// The simulated robot's access services, apart from its body: auth tokens and leases, as the
// robot's auth and lease services keep them (SPOT_API.md §7): a tree of resources (body ⊃
// {mobility, full-arm ⊃ {arm, gripper}}) whose lease on a parent owns its whole subtree; one epoch
// per lease service; AcquireLease only while no owner holds a fresh lease on any part (TakeLease
// takes it anyway); a lease not retained goes stale (another client may then acquire it; its owner
// may go on using it until then); a command's lease older than the latest one seen is refused.
#ifndef LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ACCESS_H_
#define LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ACCESS_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace losae::sim {

// The resource tree, parents before children.
struct LeaseResourceNode {
  std::string resource;
  std::string parent;  // empty for "body"
};
const std::vector<LeaseResourceNode>& LeaseResourceTree();

struct SimLease {
  std::string resource;
  std::string epoch;
  std::vector<uint32_t> sequence;
  std::string owner;
};

enum class LeaseCheck { kOk, kInvalid, kOlder, kRevoked, kWrongEpoch, kUnmanaged };

struct SimAccessConfig {
  std::string username;
  std::string password;
  absl::Duration token_lifetime;
  // A lease not retained for this long goes stale and is revoked.
  absl::Duration lease_timeout;
  uint64_t seed = 1;
};

class SimAccess {
 public:
  explicit SimAccess(SimAccessConfig config);

  // Auth: a token for valid credentials, or re-minted from a valid token.
  absl::StatusOr<std::string> Login(const std::string& username, const std::string& password);
  absl::StatusOr<std::string> Refresh(const std::string& token);
  bool TokenValid(const std::string& token);

  // A lease on a resource of the tree (INVALID_ARGUMENT for another; ALREADY_EXISTS naming the
  // owner while a fresh lease is held on any part of it, unless `take`).
  absl::StatusOr<SimLease> AcquireLease(const std::string& resource, const std::string& client,
                                        bool take);
  // A command's lease: it must own every leaf under its resource, and be no older than the
  // latest lease used on each (a sub-lease [n, k] is newer than [n]; [n, k-1] older than [n, k]).
  LeaseCheck CheckLease(const SimLease& lease);
  LeaseCheck RetainLease(const SimLease& lease);
  LeaseCheck ReturnLease(const SimLease& lease);
  // The body's lease as last issued (its owner's), while every leaf has one.
  std::optional<SimLease> current_lease();
  struct ResourceLease {
    std::string resource;
    std::optional<SimLease> lease;  // nullopt: no owner
    bool stale = false;
  };
  // Every resource of the tree: a parent shows a lease only while one lease owns its subtree.
  std::vector<ResourceLease> ListLeases();
  void RevokeLease();
  // A reboot: every token and the lease are gone (the epoch stays: one per simulator process).
  void Forget();

 private:
  const SimAccessConfig config_;
  std::mutex mu_;
  std::mt19937_64 rng_;
  std::map<std::string, absl::Time> tokens_;
  // Per leaf resource: the lease that owns it (as issued), when it was last used or retained, and
  // the latest lease (perhaps a sub-lease) a command used on it.
  struct Leaf {
    std::optional<SimLease> owner;
    absl::Time retained;
    std::vector<uint32_t> latest;
  };
  std::map<std::string, Leaf> leaves_;
  const std::string lease_epoch_;
  uint32_t lease_sequence_ = 0;
};

}  // namespace losae::sim

#endif  // LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ACCESS_H_
