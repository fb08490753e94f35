#pragma once
/// @file model.h
/// @brief A model file in memory: its SFL scene (written back with every other value kept) and
/// its surfel cloud. The one entry point from a file to surfels for the tools and the viewer.

#include "levelset/base/enum_names.h"
#include "levelset/surfels/cloud.h"

#include <sfl/scene.h>

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace levelset::surfels {

struct LoadedModel {
  sfl::Scene scene;
  SurfelCloud cloud;
  /// Texture file names by ID ("" where none): what the mapping used, named in a PLY's header.
  std::vector<std::string> textures;
};

/// The file formats a model is saved in.
enum class ModelFormat {
  Auto, ///< by the extension: .ply is PLY, anything else SFL
  Sfl,
  Ply,
};
[[nodiscard]] std::span<const EnumName<ModelFormat>> model_format_names();
[[nodiscard]] ModelFormat model_format_from_string(std::string_view name); ///< @throw Error (Usage)

enum class PlyEncoding { Binary, Ascii }; ///< binary little-endian or ASCII

struct SaveOptions {
  ModelFormat format = ModelFormat::Auto;
  PlyEncoding encoding = PlyEncoding::Binary; ///< of a PLY file
};

/// True if the file is read as SFL (extension .sfl, any case).
[[nodiscard]] bool is_sfl_file(const std::filesystem::path& path);
/// True if the file has the extension .ply (any case).
[[nodiscard]] bool is_ply_file(const std::filesystem::path& path);
/// The format a model saved to `path` with `format` gets (Auto resolved by the extension).
[[nodiscard]] ModelFormat resolved_format(ModelFormat format, const std::filesystem::path& path);

/// An SFL file through cloud_from_scene(); a PLY file with a stored parameterization (vertex
/// properties theta and phi, as save_model() writes) through read_ply(), every field kept;
/// any other through import_cloud(), with a one-set scene built from the cloud (titled after
/// the file's stem).
/// @throw sfl::Error for a malformed SFL file, Error (BadInput) for other bad input
[[nodiscard]] LoadedModel load_model(const std::filesystem::path& path);

/// Writes the model as SFL (the scene) or PLY (write_ply() of table_from_model()) through a
/// temporary file renamed at the end, creating the folder.
/// @throw sfl::Error if an SFL file cannot be written, Error (Internal) for a PLY file
void save_model(const LoadedModel& model, const std::filesystem::path& path, const SaveOptions& options = {});

} // namespace levelset::surfels
