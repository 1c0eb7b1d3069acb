#include "services/spot_sim/core/sim_estop.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace losae::sim {

SimEstop::SimEstop(bool require_endpoint, uint64_t seed)
    : require_endpoint_(require_endpoint),
      rng_(seed ^ 0x657374ULL),
      config_id_(NewIdLocked("config-")),
      config_set_(absl::InfinitePast()) {}

std::string SimEstop::NewIdLocked(const char* prefix) {
  return absl::StrCat(prefix, next_id_++, "-", rng_() % 100000);
}

EstopConfigSpec SimEstop::config() const {
  std::lock_guard<std::mutex> lock(mu_);
  EstopConfigSpec config{config_id_, {}};
  for (const Endpoint& e : endpoints_) config.endpoints.push_back(e.spec);
  return config;
}

EstopSetResult SimEstop::SetConfig(const std::string& target_config_id,
                                   std::vector<EstopEndpointSpec> endpoints, bool motors_on,
                                   absl::Time now, EstopConfigSpec* active) {
  std::lock_guard<std::mutex> lock(mu_);
  auto fill_active = [&] {
    active->unique_id = config_id_;
    active->endpoints.clear();
    for (const Endpoint& e : endpoints_) active->endpoints.push_back(e.spec);
  };
  fill_active();
  if (target_config_id != config_id_) return EstopSetResult::kInvalidId;
  if (motors_on) return EstopSetResult::kMotorsOn;
  for (const EstopEndpointSpec& e : endpoints) {
    if (e.role.empty() || e.timeout <= absl::ZeroDuration() ||
        e.cut_power_timeout < absl::ZeroDuration() ||
        (e.role == "PDB_rooted" && e.timeout > kMaxPdbRootedTimeout)) {
      return EstopSetResult::kInvalidEndpoint;
    }
  }
  config_id_ = NewIdLocked("config-");
  config_set_ = now;
  endpoints_.clear();
  for (EstopEndpointSpec& spec : endpoints) {
    spec.unique_id = NewIdLocked("endpoint-");
    Endpoint e;
    e.spec = std::move(spec);
    e.level_since = now;
    endpoints_.push_back(std::move(e));
  }
  fill_active();
  return EstopSetResult::kOk;
}

EstopRegisterResult SimEstop::Register(const std::string& target_config_id,
                                       const EstopEndpointSpec& target,
                                       const EstopEndpointSpec& endpoint, absl::Time now,
                                       EstopEndpointSpec* registered) {
  std::lock_guard<std::mutex> lock(mu_);
  if (target_config_id != config_id_) return EstopRegisterResult::kConfigMismatch;
  auto it = std::find_if(endpoints_.begin(), endpoints_.end(), [&](const Endpoint& e) {
    return target.unique_id.empty() ? e.spec.role == target.role
                                    : e.spec.unique_id == target.unique_id;
  });
  if (it == endpoints_.end()) return EstopRegisterResult::kEndpointMismatch;
  if (endpoint.role != it->spec.role || endpoint.timeout <= absl::ZeroDuration() ||
      endpoint.cut_power_timeout < absl::ZeroDuration() ||
      (endpoint.role == "PDB_rooted" && endpoint.timeout > kMaxPdbRootedTimeout)) {
    return EstopRegisterResult::kInvalidEndpoint;
  }
  // The client's name and timeouts; the robot's id for the slot.
  const std::string id = it->spec.unique_id;
  it->spec = endpoint;
  it->spec.unique_id = id;
  it->registered = true;
  it->challenge = rng_();
  it->last_valid.reset();
  it->level = EstopLevel::kCut;
  it->level_since = now;
  *registered = it->spec;
  return EstopRegisterResult::kOk;
}

EstopDeregisterResult SimEstop::Deregister(const std::string& target_config_id,
                                           const EstopEndpointSpec& target, bool motors_on) {
  std::lock_guard<std::mutex> lock(mu_);
  if (target_config_id != config_id_) return EstopDeregisterResult::kConfigMismatch;
  auto it = std::find_if(endpoints_.begin(), endpoints_.end(), [&](const Endpoint& e) {
    return e.registered && e.spec.unique_id == target.unique_id;
  });
  if (it == endpoints_.end()) return EstopDeregisterResult::kEndpointMismatch;
  if (motors_on) return EstopDeregisterResult::kMotorsOn;
  it->registered = false;
  it->last_valid.reset();
  it->level = EstopLevel::kCut;
  return EstopDeregisterResult::kOk;
}

EstopCheckInResult SimEstop::CheckIn(const std::string& endpoint_id, uint64_t challenge,
                                     uint64_t response, EstopLevel level, absl::Time now,
                                     uint64_t* next_challenge) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = std::find_if(endpoints_.begin(), endpoints_.end(), [&](const Endpoint& e) {
    return e.registered && e.spec.unique_id == endpoint_id;
  });
  if (it == endpoints_.end()) return EstopCheckInResult::kEndpointUnknown;
  const bool valid = challenge == it->challenge && response == ~it->challenge;
  it->challenge = rng_();
  *next_challenge = it->challenge;
  // An incorrect pair does not reset the timeout (BD's estop_service.md).
  if (!valid) return EstopCheckInResult::kIncorrectChallengeResponse;
  // A check-in after the timeout passed does not clear the stop by itself being late: the level
  // is what this check-in says from now on.
  if (level != it->level || StoppedSinceLocked(*it, now).has_value()) it->level_since = now;
  it->level = level;
  it->last_valid = now;
  return EstopCheckInResult::kOk;
}

std::optional<absl::Time> SimEstop::StoppedSinceLocked(const Endpoint& e, absl::Time now) {
  if (!e.registered || !e.last_valid.has_value()) return e.level_since;
  if (e.level != EstopLevel::kNone) return e.level_since;
  const absl::Time timed_out = *e.last_valid + e.spec.timeout;
  if (timed_out <= now) return timed_out;
  return std::nullopt;
}

EstopLevel SimEstop::LevelLocked(const Endpoint& e, absl::Time now) const {
  if (!e.registered || !e.last_valid.has_value()) return EstopLevel::kCut;
  if (e.level != EstopLevel::kNone) return e.level;
  // A missed check-in stops the robot at the endpoint's own level for that: settle first when it
  // has a cut-power timeout.
  if (*e.last_valid + e.spec.timeout <= now) {
    return e.spec.cut_power_timeout > absl::ZeroDuration() ? EstopLevel::kSettleThenCut
                                                           : EstopLevel::kCut;
  }
  return EstopLevel::kNone;
}

EstopStatus SimEstop::Status(absl::Time now) const {
  std::lock_guard<std::mutex> lock(mu_);
  EstopStatus status;
  status.level = EstopLevel::kNone;
  for (const Endpoint& e : endpoints_) {
    EstopEndpointStatus out;
    out.endpoint = e.spec;
    out.level = LevelLocked(e, now);
    if (e.last_valid.has_value()) out.since_valid_check_in = now - *e.last_valid;
    if (out.level > status.level) {
      status.level = out.level;
      const std::string who = absl::StrCat("endpoint \"", e.spec.name, "\" (", e.spec.role, ")");
      if (!e.registered) {
        status.details = absl::StrCat("endpoint slot ", e.spec.role, " is not registered");
      } else if (!e.last_valid.has_value()) {
        status.details = absl::StrCat(who, " has not checked in");
      } else if (e.level != EstopLevel::kNone) {
        status.details = absl::StrCat(who, " checked in at a stop level");
      } else {
        status.details = absl::StrCat(who, " missed its check-in (timeout ",
                                      absl::FormatDuration(e.spec.timeout), ")");
      }
    }
    status.endpoints.push_back(std::move(out));
  }
  if (endpoints_.empty() && require_endpoint_) {
    status.level = EstopLevel::kCut;
    status.details = "no estop endpoint is configured: register one (SetEstopConfig, "
                     "RegisterEstopEndpoint, then EstopCheckIn)";
  }
  return status;
}

std::optional<absl::Time> SimEstop::StoppedSince(absl::Time now) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (endpoints_.empty()) {
    if (require_endpoint_) return config_set_;
    return std::nullopt;
  }
  std::optional<absl::Time> earliest;
  for (const Endpoint& e : endpoints_) {
    std::optional<absl::Time> since = StoppedSinceLocked(e, now);
    if (since.has_value() && (!earliest.has_value() || *since < *earliest)) earliest = since;
  }
  return earliest;
}

void SimEstop::Forget(absl::Time now) {
  std::lock_guard<std::mutex> lock(mu_);
  for (Endpoint& e : endpoints_) {
    e.registered = false;
    e.last_valid.reset();
    e.level = EstopLevel::kCut;
    e.level_since = now;
  }
}

}  // namespace losae::sim
