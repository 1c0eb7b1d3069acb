#include "services/perception/core/label_map.h"

#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/world/world.h"
#include "nlohmann/json.hpp"

namespace losae::perception {

absl::StatusOr<LabelMap> ParseLabelMap(absl::string_view json_text) {
  const nlohmann::json root =
      nlohmann::json::parse(json_text.begin(), json_text.end(), nullptr, false);
  if (root.is_discarded() || !root.is_object()) {
    return absl::InvalidArgumentError("label map: not a JSON object");
  }
  if (root.contains("waypoints")) {
    absl::StatusOr<world::World> world = world::ParseWorld(json_text);
    if (!world.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("label map (a world file): ", world.status().message()));
    }
    return world::MarkerLabels(*world);
  }
  const nlohmann::json& markers = root.contains("markers") ? root["markers"] : root;
  if (!markers.is_object())
    return absl::InvalidArgumentError("label map: \"markers\" is not an object");
  LabelMap labels;
  for (auto it = markers.begin(); it != markers.end(); ++it) {
    int id = -1;
    if (!absl::SimpleAtoi(it.key(), &id) || id < 0 || id > world::kMaxMarkerId) {
      return absl::InvalidArgumentError(absl::StrCat(
          "label map: \"", it.key(), "\" is not a marker id in 0..", world::kMaxMarkerId));
    }
    if (!it->is_string() || it->get<std::string>().empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("label map: marker ", id, " needs a non-empty label"));
    }
    labels[id] = it->get<std::string>();
  }
  if (labels.empty()) return absl::InvalidArgumentError("label map: no markers");
  return labels;
}

absl::StatusOr<LabelMap> LoadLabelMapFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open label map ", path));
  std::stringstream text;
  text << in.rdbuf();
  absl::StatusOr<LabelMap> labels = ParseLabelMap(text.str());
  if (!labels.ok()) {
    return absl::Status(labels.status().code(),
                        absl::StrCat(path, ": ", labels.status().message()));
  }
  return labels;
}

}  // namespace losae::perception
