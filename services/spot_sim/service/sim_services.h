// The Spot API subset (and losae.v1.SimControl) served over a SimRobot. Each service only converts
// between bosdyn.api messages and SimRobot calls, fills response headers as Boston Dynamics' own
// servicers do, and checks the :authority, the bearer token (all services but auth and robot-id)
// and the lease.
#ifndef LOSAE_SERVICES_SPOT_SIM_SERVICE_SIM_SERVICES_H_
#define LOSAE_SERVICES_SPOT_SIM_SERVICE_SIM_SERVICES_H_

#include <memory>
#include <vector>

#include "common/runtime/access_gate.h"
#include "common/runtime/server.h"
#include "services/spot_sim/core/sim_robot.h"

namespace losae::sim {

// Service names, gRPC types and authorities the simulated directory lists.
struct DirectoryEntry {
  const char* name;
  const char* type;
  const char* authority;
};
const std::vector<DirectoryEntry>& SimDirectory();

// Owns the service implementations; Registrations() hands them to runtime::Server.
class SimServices {
 public:
  // `check_authority`: refuse a call whose :authority is not its service's, as the robot does.
  SimServices(SimRobot* robot, bool check_authority = true);
  ~SimServices();
  std::vector<runtime::ServiceRegistration> Registrations();
  // Serves losae.v1.SimControl too (staging, faults, ground truth, reboot: whoever reaches it can
  // estop the robot or move objects), behind `gate` (none: open). Off unless called.
  void EnableSimControl(runtime::AccessGate* gate);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace losae::sim

#endif  // LOSAE_SERVICES_SPOT_SIM_SERVICE_SIM_SERVICES_H_
