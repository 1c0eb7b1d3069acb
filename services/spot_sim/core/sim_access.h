// The simulated robot's access services, apart from its body: auth tokens and the body lease, as
// the robot's auth and lease services keep them (one lease epoch per boot, refusal while another
// client holds the lease, staleness when not retained).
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

  // Leases on "body".
  absl::StatusOr<SimLease> AcquireLease(const std::string& resource, const std::string& client,
                                        bool take);
  LeaseCheck CheckLease(const SimLease& lease);
  LeaseCheck RetainLease(const SimLease& lease);
  LeaseCheck ReturnLease(const SimLease& lease);
  std::optional<SimLease> current_lease();
  void RevokeLease();
  // A reboot: every token and the lease are gone (the epoch stays: one per simulator process).
  void Forget();

 private:
  const SimAccessConfig config_;
  std::mutex mu_;
  std::mt19937_64 rng_;
  std::map<std::string, absl::Time> tokens_;
  std::optional<SimLease> lease_;
  absl::Time lease_retained_;
  const std::string lease_epoch_;
  uint32_t lease_sequence_ = 0;
};

}  // namespace losae::sim

#endif  // LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ACCESS_H_
