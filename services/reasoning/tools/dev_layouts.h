// Development farms laid out on the ground, so that the offline scorer's calibration can be judged
// by the searches it leads to and not by label ranks alone. A search orders the stops whose
// probabilities hardly differ by distance, and gives up once it has covered most of the mass: a
// near label that ranks well but holds little more than the uniform floor is still left unsearched
// about half the time. Only a search on a map shows that.
#ifndef LOSAE_SERVICES_REASONING_TOOLS_DEV_LAYOUTS_H_
#define LOSAE_SERVICES_REASONING_TOOLS_DEV_LAYOUTS_H_

#include <cstdint>

#include "common/world/world.h"
#include "services/reasoning/tools/dev_set.h"

namespace losae::reasoning {

struct DevLayoutOptions {
  double field_width_m = 60;
  double field_depth_m = 40;
  double min_place_gap_m = 9;    // between the centres of two places
  double place_radius_m = 2.5;   // a place's stops stand on a circle this wide around its centre
  int labels_per_stop = 3;       // a place's labels, in order, this many to a stop
};

// One layout of `farm`: each place a cluster of stops, the clusters scattered over the field, a
// start stop ("start") holding nothing, straight-line edges between every two stops; one trial per
// item, its target at a stop that holds one of its near labels (chosen with the seed), started from
// "start". The same seed gives the same world; it passes world::ValidateWorld.
world::World LayOutDevFarm(const DevFarm& farm, uint64_t seed, const DevLayoutOptions& options = {});

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_TOOLS_DEV_LAYOUTS_H_
