#pragma once
// The project keys of the anchor JSON ("textures", "options"; see anchors.h), read and
// written apart from the anchors themselves.
#include "levelset/texturemap/anchors.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace levelset::texturemap::detail {

/// Reads "textures", "options" and "patch_map" of `doc` (an object) into `set`. @throw Error (BadInput) naming the key
void read_project_keys(const nlohmann::json& doc, const std::string& source, AnchorSet& set);
/// Adds "textures", "patch_map" (if any) and "options" (if set) to `doc`.
void write_project_keys(const AnchorSet& set, nlohmann::json& doc);

/// Relative texture paths read from a file in `folder`, as paths from the working folder.
void texture_paths_from_folder(AnchorSet& set, const std::filesystem::path& folder);
/// Texture paths as stored in a file in `folder`: relative to it.
void texture_paths_to_folder(AnchorSet& set, const std::filesystem::path& folder);

} // namespace levelset::texturemap::detail
