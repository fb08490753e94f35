#pragma once
/// @file patch_mode.h
/// @brief The choice of where an anchored patch takes its (u, v) from (patch_map.h), apart
/// so the anchor file can name it per texture.

#include "levelset/base/enum_names.h"

#include <span>
#include <string_view>

namespace levelset::texturemap {

/// Where an anchored patch takes its (u, v) from.
enum class PatchMap {
  Sphere,  ///< barycentric in the sphere's directions (texture_mapper.h)
  Surface, ///< barycentric in a conformal flattening of the patch's surface (this file)
};
/// "sphere", "surface".
[[nodiscard]] std::span<const EnumName<PatchMap>> patch_map_names();
[[nodiscard]] std::string_view to_string(PatchMap m);
[[nodiscard]] PatchMap patch_map_from_string(std::string_view); ///< @throw Error (Usage)
[[nodiscard]] std::string_view description(PatchMap m);

} // namespace levelset::texturemap
