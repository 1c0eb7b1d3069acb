// The simulator request that puts a trial's target on the farm (its marker, position and
// waypoint), for every tool that stages a trial: `losae sim place` and losae-eval's sim mode.
#ifndef LOSAE_TOOLS_SIM_REQUESTS_PLACE_TARGET_H_
#define LOSAE_TOOLS_SIM_REQUESTS_PLACE_TARGET_H_

#include <array>
#include <string>

#include "common/world/world.h"
#include "losae/v1/sim_control.pb.h"

namespace losae::tools {

// An object put at `xyz` (map frame) by `waypoint`, carrying ArUco marker `marker` (-1: none).
v1::PlaceObjectRequest PlaceObjectAt(const std::string& label, const std::string& waypoint,
                                     const std::array<double, 3>& xyz, int marker);

// The target of `trial` with the ArUco marker the world's marker map gives it (-1 when none).
v1::PlaceObjectRequest PlaceTrialTarget(const world::World& world, const world::Trial& trial);

}  // namespace losae::tools

#endif  // LOSAE_TOOLS_SIM_REQUESTS_PLACE_TARGET_H_
