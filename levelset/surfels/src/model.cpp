#include "levelset/surfels/model.h"

#include "levelset/surfels/import.h"
#include "levelset/surfels/ply.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/surfels/surfel_table.h"

#include <sfl/io.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <string>

namespace levelset::surfels {
namespace {

constexpr std::array<EnumName<ModelFormat>, 3> kModelFormatNames = {{
    {ModelFormat::Auto, "auto", "by the output's extension: .ply is PLY, else SFL"},
    {ModelFormat::Sfl, "sfl", "Pointshop3D SFL, every stored field of the input kept"},
    {ModelFormat::Ply, "ply", "PLY, one vertex per surfel, readable by MeshLab, CloudCompare and Open3D"},
}};

bool has_extension(const std::filesystem::path& path, const std::string& wanted) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == wanted;
}

} // namespace

std::span<const EnumName<ModelFormat>> model_format_names() { return kModelFormatNames; }

ModelFormat model_format_from_string(std::string_view name) {
  return enum_from_name(model_format_names(), name, "output format");
}

bool is_sfl_file(const std::filesystem::path& path) { return has_extension(path, ".sfl"); }
bool is_ply_file(const std::filesystem::path& path) { return has_extension(path, ".ply"); }

ModelFormat resolved_format(ModelFormat format, const std::filesystem::path& path) {
  if (format != ModelFormat::Auto) return format;
  return is_ply_file(path) ? ModelFormat::Ply : ModelFormat::Sfl;
}

LoadedModel load_model(const std::filesystem::path& path) {
  if (is_ply_file(path) && ply_has_parameterization(path)) return model_from_table(read_ply(path), path.stem().string());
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

void save_model(const LoadedModel& model, const std::filesystem::path& path, const SaveOptions& options) {
  const std::filesystem::path parent = path.parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  if (resolved_format(options.format, path) == ModelFormat::Ply)
    write_ply(table_from_model(model), path, options.encoding);
  else
    sfl::write_file(path.string(), model.scene);
}

} // namespace levelset::surfels
