// libFuzzer: what a robot answers, as the Spot client reads it — any bytes protobuf parses as a
// hand capture, a GraphNav graph, a frame tree or a command, lease, power, navigation or
// manipulation answer. The first byte chooses which. Nothing may crash, and a capture that is taken
// must be as large as its header says.
#include <cstddef>
#include <cstdint>
#include <string>

#include "bosdyn/api/graph_nav/graph_nav.pb.h"
#include "bosdyn/api/image.pb.h"
#include "common/spot_client/pose_proto.h"
#include "common/spot_client/responses.h"
#include "common/spot_client/spot_errors.h"

namespace api = bosdyn::api;
namespace gn = bosdyn::api::graph_nav;

namespace {

template <typename Message>
bool Parse(const uint8_t* data, size_t size, Message* message) {
  return message->ParseFromArray(data, static_cast<int>(size));
}

// An enum value from the input's first bytes (proto3 enums are open: any int32 may arrive).
int32_t Int(const uint8_t* data, size_t size) {
  int32_t v = 0;
  for (size_t i = 0; i < size && i < 4; ++i) v = static_cast<int32_t>((v << 8) | data[i]);
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t kind = data[0];
  ++data;
  --size;
  switch (kind % 8) {
    case 0: {
      api::GetImageResponse response;
      if (!Parse(data, size, &response)) return 0;
      absl::StatusOr<losae::spot::HandCapture> capture =
          losae::spot::HandCaptureFromResponse(response);
      if (capture.ok()) {
        const losae::spot::CameraImage& image = capture->image;
        const size_t pixels = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
        if (image.width < 1 || image.height < 1 || image.rgb.size() != pixels * 3 ||
            image.depth_mm.size() != pixels)
          __builtin_trap();
      }
      break;
    }
    case 1: {
      gn::DownloadGraphResponse response;
      if (Parse(data, size, &response)) (void)losae::spot::MapFromGraph(response.graph());
      break;
    }
    case 2: {
      api::FrameTreeSnapshot tree;
      if (!Parse(data, size, &tree)) return 0;
      for (const auto& [child, edge] : tree.child_to_parent_edge_map()) {
        (void)losae::spot::FrameTreeTransform(tree, "odom", child);
        (void)losae::spot::FrameTreeTransform(tree, child, edge.parent_frame_name());
      }
      break;
    }
    case 3: {
      api::RobotCommandResponse response;
      if (Parse(data, size, &response)) (void)losae::spot::FromRobotCommand(response);
      break;
    }
    case 4: {
      api::AcquireLeaseResponse response;
      if (Parse(data, size, &response)) (void)losae::spot::FromAcquireLease(response);
      api::LeaseUseResult result;
      if (Parse(data, size, &result)) (void)losae::spot::FromLeaseUseResult(result);
      break;
    }
    case 5: {
      api::CommonError error;
      if (Parse(data, size, &error)) (void)losae::spot::FromCommonError(error, "Fuzz");
      break;
    }
    case 6: {
      const int32_t v = Int(data, size);
      (void)losae::spot::FromPowerCommand(static_cast<api::PowerCommandStatus>(v));
      (void)losae::spot::FromCommandFeedbackStatus(
          static_cast<api::RobotCommandFeedbackStatus::Status>(v), "stand");
      (void)losae::spot::FromNavigateTo(static_cast<gn::NavigateToResponse::Status>(v), "w1");
      (void)losae::spot::FromNavigationFeedback(
          static_cast<gn::NavigationFeedbackResponse::Status>(v), "w1");
      (void)losae::spot::FromSetLocalization(static_cast<gn::SetLocalizationResponse::Status>(v));
      (void)losae::spot::FromManipulationState(static_cast<api::ManipulationFeedbackState>(v));
      break;
    }
    default: {
      const std::string message(reinterpret_cast<const char*>(data), size);
      (void)losae::spot::FromTransport(
          grpc::Status(static_cast<grpc::StatusCode>(Int(data, size) & 0x1f), message), "Fuzz");
      break;
    }
  }
  return 0;
}
