// libFuzzer: the world-file parser (an operator's file, or one from a farm's map tool).
#include <cstddef>
#include <cstdint>

#include "common/world/world.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<losae::world::World> world = losae::world::ParseWorld(text);
  if (world.ok()) {
    (void)losae::world::LabelsByWaypoint(*world);
    (void)losae::world::RoomMembership(*world);
  }
  return 0;
}
