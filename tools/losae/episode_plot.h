// The picture of an episode an operator would rather look at than read: the farm (rooms, edges,
// waypoints), the remembered objects coloured by probability, the first planned route, the path
// walked and where the target was found, with a legend.
#ifndef LOSAE_TOOLS_LOSAE_EPISODE_PLOT_H_
#define LOSAE_TOOLS_LOSAE_EPISODE_PLOT_H_

#include <string>

#include "absl/status/status.h"
#include "common/world/world.h"
#include "losae/v1/orchestrator.pb.h"

namespace losae::cli {

// `world` gives the map's geometry and rooms; required.
absl::Status PlotEpisode(const v1::Episode& episode, const v1::ListObjectsResponse& objects,
                         const world::World* world, const std::string& png_path);

}  // namespace losae::cli

#endif  // LOSAE_TOOLS_LOSAE_EPISODE_PLOT_H_
