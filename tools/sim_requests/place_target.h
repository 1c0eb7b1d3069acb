// The simulator request that puts a trial's target on the farm (its marker, position and
// waypoint), for every tool that stages a trial: `losae sim place` and losae-eval's sim mode.
#ifndef LOSAE_TOOLS_SIM_REQUESTS_PLACE_TARGET_H_
#define LOSAE_TOOLS_SIM_REQUESTS_PLACE_TARGET_H_

#include "common/world/world.h"
#include "losae/v1/sim_control.pb.h"

namespace losae::tools {

// The target of `trial` with the ArUco marker the world's marker map gives it (-1 when none).
v1::PlaceObjectRequest PlaceTrialTarget(const world::World& world, const world::Trial& trial);

}  // namespace losae::tools

#endif  // LOSAE_TOOLS_SIM_REQUESTS_PLACE_TARGET_H_
