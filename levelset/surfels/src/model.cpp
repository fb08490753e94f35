#include "levelset/surfels/model.h"

#include "levelset/surfels/import.h"
#include "levelset/surfels/sfl_bridge.h"

#include <sfl/io.h>

#include <algorithm>
#include <cctype>
#include <string>

namespace levelset::surfels {

bool is_sfl_file(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".sfl";
}

LoadedModel load_model(const std::filesystem::path& path) {
  LoadedModel model;
  if (is_sfl_file(path)) {
    model.scene = sfl::read_file(path.string());
    model.cloud = cloud_from_scene(model.scene);
  } else {
    model.cloud = import_cloud(path);
    model.scene = scene_from_cloud(model.cloud, path.stem().string());
  }
  return model;
}

void save_model(const LoadedModel& model, const std::filesystem::path& path) {
  const std::filesystem::path parent = path.parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  sfl::write_file(path.string(), model.scene);
}

} // namespace levelset::surfels
