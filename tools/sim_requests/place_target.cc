#include "tools/sim_requests/place_target.h"

namespace losae::tools {

v1::PlaceObjectRequest PlaceTrialTarget(const world::World& world, const world::Trial& trial) {
  int marker = -1;
  for (const auto& [id, label] : world::MarkerLabels(world)) {
    if (label == trial.target) marker = id;
  }
  return PlaceObjectAt(trial.target, trial.target_waypoint, trial.target_xyz, marker);
}

v1::PlaceObjectRequest PlaceObjectAt(const std::string& label, const std::string& waypoint,
                                     const std::array<double, 3>& xyz, int marker) {
  v1::PlaceObjectRequest request;
  request.set_label(label);
  request.set_waypoint_id(waypoint);
  request.mutable_position()->set_x(xyz[0]);
  request.mutable_position()->set_y(xyz[1]);
  request.mutable_position()->set_z(xyz[2]);
  request.set_marker_id(marker);
  return request;
}

}  // namespace losae::tools
