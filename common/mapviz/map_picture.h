// The pictures of the farm a worker would rather look at than read, as PNG bytes: an episode
// (rooms, edges, waypoints, the remembered objects coloured by probability, the first planned
// route, the path walked and where the target was found, with a legend) and the farm (the
// remembered objects by label). One drawing for `losae episode --plot` and the orchestrator's
// GetEpisodeMap/GetFarmMap.
#ifndef LOSAE_COMMON_MAPVIZ_MAP_PICTURE_H_
#define LOSAE_COMMON_MAPVIZ_MAP_PICTURE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/world/world.h"
#include "losae/v1/orchestrator.pb.h"
#include "losae/v1/types.pb.h"

namespace losae::mapviz {

// Pictures are at most this wide and high, and at least kMinSide.
inline constexpr int kMaxSide = 4096;
inline constexpr int kMinSide = 64;

struct PictureSize {
  int width = 1100;
  int height = 800;
};
// 0 × 0 is the default size; otherwise each side within kMinSide..kMaxSide (INVALID_ARGUMENT
// naming the side otherwise). One side 0 keeps the default's aspect.
absl::StatusOr<PictureSize> CheckSize(int width, int height);

// Where a picture's text went (pixels; `scale` the Hershey font scale), for tests: every text
// inside the picture, none over another, none smaller than a tablet can show.
struct PlacedText {
  std::string text;
  int x = 0, y = 0, width = 0, height = 0;
  double scale = 0;
};
struct PlacedObject {
  std::string id;
  int x = 0, y = 0;  // the centre of its square
};
struct PictureLayout {
  PlacedText title;
  PlacedText legend;               // its box
  std::vector<PlacedText> texts;   // the labels on the map, then the legend's rows
  std::vector<PlacedObject> objects;
};

// The waypoint graph of a world file, rooms included (what the robot's map holds).
v1::WaypointGraph MapOfWorld(const world::World& world);

// `map` is the farm's waypoint graph (rooms from Waypoint.room); FAILED_PRECONDITION when it has
// no waypoint.
// Labels are named where they overlap no other text (the likeliest objects', with their
// probability, first); the legend sits right of the map, or under it on a narrow picture; text is
// never below the size a tablet shows legibly.
absl::StatusOr<std::string> DrawEpisodePng(const v1::WaypointGraph& map,
                                           const std::string& farm_name, const v1::Episode& episode,
                                           const std::vector<v1::SeenObject>& objects,
                                           PictureSize size, PictureLayout* layout = nullptr);
absl::StatusOr<std::string> DrawFarmPng(const v1::WaypointGraph& map, const std::string& farm_name,
                                        const std::vector<v1::SeenObject>& objects,
                                        PictureSize size, PictureLayout* layout = nullptr);

}  // namespace losae::mapviz

#endif  // LOSAE_COMMON_MAPVIZ_MAP_PICTURE_H_
