// Marker id → label for the aruco detector. A file is either {"0": "hammer", "1": "bucket"} (or the
// same under "markers"), or a world file, whose objects and trial targets give the map
// (world::MarkerLabels) so the simulator's farm needs no separate file.
#ifndef LOSAE_SERVICES_PERCEPTION_CORE_LABEL_MAP_H_
#define LOSAE_SERVICES_PERCEPTION_CORE_LABEL_MAP_H_

#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace losae::perception {

using LabelMap = std::map<int, std::string>;

absl::StatusOr<LabelMap> ParseLabelMap(absl::string_view json_text);
absl::StatusOr<LabelMap> LoadLabelMapFile(const std::string& path);

}  // namespace losae::perception

#endif  // LOSAE_SERVICES_PERCEPTION_CORE_LABEL_MAP_H_
