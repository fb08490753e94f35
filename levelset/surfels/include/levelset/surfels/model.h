#pragma once
/// @file model.h
/// @brief A model file in memory: its SFL scene (written back with every other value kept) and
/// its surfel cloud. The one entry point from a file to surfels for the tools and the viewer.

#include "levelset/surfels/cloud.h"

#include <sfl/scene.h>

#include <filesystem>

namespace levelset::surfels {

struct LoadedModel {
  sfl::Scene scene;
  SurfelCloud cloud;
};

/// True if the file is read as SFL (extension .sfl, any case).
[[nodiscard]] bool is_sfl_file(const std::filesystem::path& path);

/// An SFL file through cloud_from_scene(); any other through import_cloud(), with a one-set
/// scene built from the cloud (titled after the file's stem).
/// @throw sfl::Error for a malformed SFL file, Error (BadInput) for other bad input
[[nodiscard]] LoadedModel load_model(const std::filesystem::path& path);

/// Writes the scene as SFL through a temporary file renamed at the end, creating the folder.
/// @throw sfl::Error if it cannot be written
void save_model(const LoadedModel& model, const std::filesystem::path& path);

} // namespace levelset::surfels
