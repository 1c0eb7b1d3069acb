// The simulated robot's software estop, as BD's estop service keeps it (SPOT_API.md §8): a
// configuration of endpoints, each registered by a client and kept alive by check-ins that answer
// the robot's last challenge with its ones' complement. Motor power is allowed only while every
// endpoint of the configuration has checked in at "none" within its timeout; an endpoint that
// stops checking in (its client died, the radio link dropped) stops the robot at its timeout.
// Pure and clock-driven: every question names the time it is asked at.
#ifndef LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ESTOP_H_
#define LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ESTOP_H_

#include <cstdint>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace losae::sim {

// Ordered by severity, as the robot combines its endpoints' levels.
enum class EstopLevel { kNone, kSettleThenCut, kCut };

struct EstopEndpointSpec {
  std::string role;
  std::string name;
  std::string unique_id;  // assigned by the robot when the configuration is set
  absl::Duration timeout;
  absl::Duration cut_power_timeout;  // zero: none
};

struct EstopConfigSpec {
  std::string unique_id;
  std::vector<EstopEndpointSpec> endpoints;
};

enum class EstopSetResult { kOk, kInvalidId, kMotorsOn, kInvalidEndpoint };
enum class EstopRegisterResult { kOk, kEndpointMismatch, kConfigMismatch, kInvalidEndpoint };
enum class EstopDeregisterResult { kOk, kEndpointMismatch, kConfigMismatch, kMotorsOn };
enum class EstopCheckInResult { kOk, kEndpointUnknown, kIncorrectChallengeResponse };

struct EstopEndpointStatus {
  EstopEndpointSpec endpoint;
  EstopLevel level = EstopLevel::kCut;
  // Since its last valid check-in; nullopt when it never made one.
  std::optional<absl::Duration> since_valid_check_in;
};

struct EstopStatus {
  EstopLevel level = EstopLevel::kCut;
  std::string details;  // why the robot is stopped; empty at kNone
  std::vector<EstopEndpointStatus> endpoints;
};

// The PDB_rooted endpoint is verified in the robot's firmware, which bounds its timeout.
inline constexpr absl::Duration kMaxPdbRootedTimeout = absl::Seconds(65530);

class SimEstop {
 public:
  // `require_endpoint`: as a robot out of the box, motor power needs at least one registered
  // endpoint (false: an empty configuration allows power, as software 3.3+ may be set up).
  SimEstop(bool require_endpoint, uint64_t seed);

  EstopConfigSpec config() const;
  // Replaces the configuration (its endpoints forgotten: the robot stops as if they had cut);
  // refused while the motors are on. The robot assigns each endpoint's unique_id.
  EstopSetResult SetConfig(const std::string& target_config_id,
                           std::vector<EstopEndpointSpec> endpoints, bool motors_on,
                           absl::Time now, EstopConfigSpec* active);
  // Registers a client as the configuration's endpoint matching `target` (by unique_id, else by
  // role); `registered` gets the endpoint as the robot keeps it.
  EstopRegisterResult Register(const std::string& target_config_id, const EstopEndpointSpec& target,
                               const EstopEndpointSpec& endpoint, absl::Time now,
                               EstopEndpointSpec* registered);
  EstopDeregisterResult Deregister(const std::string& target_config_id,
                                   const EstopEndpointSpec& target, bool motors_on);
  // A check-in at `level`; `next_challenge` gets the challenge to answer next time (also after an
  // incorrect response, as the robot sends one).
  EstopCheckInResult CheckIn(const std::string& endpoint_id, uint64_t challenge, uint64_t response,
                             EstopLevel level, absl::Time now, uint64_t* next_challenge);

  EstopStatus Status(absl::Time now) const;
  // The moment the robot became stopped, if it is stopped at `now`: when the first endpoint cut
  // or missed its timeout (what motion stops at), or when the configuration was set without any.
  std::optional<absl::Time> StoppedSince(absl::Time now) const;
  // A reboot: the configuration stays, every registration and check-in is gone.
  void Forget(absl::Time now);

 private:
  struct Endpoint {
    EstopEndpointSpec spec;
    bool registered = false;
    uint64_t challenge = 0;
    std::optional<absl::Time> last_valid;
    EstopLevel level = EstopLevel::kCut;
    absl::Time level_since;  // when the level it last checked in at was set
  };
  // When endpoint `e` stopped the robot, if it has by `now`.
  static std::optional<absl::Time> StoppedSinceLocked(const Endpoint& e, absl::Time now);
  EstopLevel LevelLocked(const Endpoint& e, absl::Time now) const;
  std::string NewIdLocked(const char* prefix);

  const bool require_endpoint_;
  mutable std::mutex mu_;
  std::mt19937_64 rng_;
  std::string config_id_;
  absl::Time config_set_;
  std::vector<Endpoint> endpoints_;
  uint64_t next_id_ = 1;
};

}  // namespace losae::sim

#endif  // LOSAE_SERVICES_SPOT_SIM_CORE_SIM_ESTOP_H_
