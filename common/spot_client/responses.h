// What the robot answers, turned into the client's types: checked as untrusted input (a robot
// across a network, or a faulty one, may send anything) and pure, so that the same code is
// unit-tested and fuzzed (tests/fuzz/spot_response_fuzz.cc). Internal to common/spot_client.
#ifndef LOSAE_COMMON_SPOT_CLIENT_RESPONSES_H_
#define LOSAE_COMMON_SPOT_CLIENT_RESPONSES_H_

#include "absl/status/statusor.h"
#include "bosdyn/api/graph_nav/graph_nav.pb.h"
#include "bosdyn/api/image.pb.h"
#include "common/spot_client/robot.h"

namespace losae::spot {

inline constexpr char kHandColorSource[] = "hand_color_image";
inline constexpr char kHandDepthSource[] = "hand_depth_in_hand_color_frame";
// Spot's cameras are at most 4208 × 3120 (the CAM arm's); anything larger is not an image of ours.
inline constexpr int kMaxImageSide = 8192;

struct HandCapture {
  CameraImage image;
  bosdyn::api::ImageResponse color;  // as the robot sent it, for a grasp at one of its pixels
};

// The hand camera's colour and aligned depth, as asked for (RAW RGB_U8 and DEPTH_U16): both
// present, OK, of the sizes their headers give, the same size, with the camera in the odom frame.
// DATA_LOSS (or the robot error of a failed source) names what is wrong.
absl::StatusOr<HandCapture> HandCaptureFromResponse(const bosdyn::api::GetImageResponse& response);

// The GraphNav graph as the client's map: waypoints at their recorded positions
// (waypoint_tform_ko inverted), edges with the cost annotation's length when set, else the pose
// offset's. World-level checks (finite, known ends) are WaypointGraph's.
RobotMap MapFromGraph(const bosdyn::api::graph_nav::Graph& graph);

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_RESPONSES_H_
