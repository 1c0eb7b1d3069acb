#include "tools/losae/episode_plot.h"

#include <fstream>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/mapviz/map_picture.h"

namespace losae::cli {

absl::Status PlotEpisode(const v1::Episode& episode, const v1::ListObjectsResponse& objects,
                         const world::World* world, const std::string& png_path) {
  if (world == nullptr)
    return absl::InvalidArgumentError("--plot needs --world (the farm's geometry and rooms)");
  const std::vector<v1::SeenObject> remembered(objects.objects().begin(), objects.objects().end());
  absl::StatusOr<std::string> png =
      mapviz::DrawEpisodePng(mapviz::MapOfWorld(*world), world->name, episode, remembered, {});
  if (!png.ok()) return png.status();
  std::ofstream out(png_path, std::ios::binary);
  out.write(png->data(), static_cast<std::streamsize>(png->size()));
  if (!out.good()) return absl::UnavailableError(absl::StrCat("cannot write ", png_path));
  return absl::OkStatus();
}

}  // namespace losae::cli
