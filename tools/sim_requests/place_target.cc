#include "tools/sim_requests/place_target.h"

namespace losae::tools {

v1::PlaceObjectRequest PlaceTrialTarget(const world::World& world, const world::Trial& trial) {
  int marker = -1;
  for (const auto& [id, label] : world::MarkerLabels(world)) {
    if (label == trial.target) marker = id;
  }
  v1::PlaceObjectRequest request;
  request.set_label(trial.target);
  request.set_waypoint_id(trial.target_waypoint);
  request.mutable_position()->set_x(trial.target_xyz[0]);
  request.mutable_position()->set_y(trial.target_xyz[1]);
  request.mutable_position()->set_z(trial.target_xyz[2]);
  request.set_marker_id(marker);
  return request;
}

}  // namespace losae::tools
