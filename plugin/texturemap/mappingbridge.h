#pragma once
/// @file mappingbridge.h
/// @brief The texture-mapping plug-in's only contact with levelset::mapping (Qt-free):
/// the same calls, in the same order, as the `surfeltex map` command, on an sfl::Scene.
///
///   parameterization: the stored one (NORMAL_INFO_THETA_PHI) if the scene has one, else
///                     first evolution + levelset::mapping::parameterize(), then stored
///   mapping:          resolve_anchors -> map_coordinates -> texture_footprints ->
///                     lookup_colours -> store_mapping (TEXTURE_UV, DIFFUSE_COLOR, FLAGS)

#include <levelset/base/interrupter.h>
#include <levelset/mapping/anchors.h>
#include <levelset/mapping/parameterization.h>
#include <levelset/mapping/surfel_model.h>
#include <levelset/mapping/texture_mapper.h>
#include <levelset/mapping/textures.h>

#include <sfl/scene.h>

#include <array>
#include <string>

namespace surfeltex::texturemap {

/// Texture image paths by ID ("" = slot empty).
using TexturePaths = std::array<std::string, levelset::mapping::kMaxTextures>;

/// Parameterization of the scene's surfels: the stored one when `reuseStored` and the
/// scene has one (`*reused` = true), else computed. Does not change the scene.
/// @throw levelset::Cancelled when interrupted, std::exception on failure
levelset::mapping::Parameterization computeParameterization(
    const sfl::Scene& scene, const levelset::mapping::ParameterizationOptions& options,
    bool reuseStored, bool* reused, levelset::Interrupter* interrupter);

/// Maps the textures onto the scene with `param` and writes the result into `scene`
/// (TEXTURE_UV, DIFFUSE_COLOR, FLAGS; see levelset/mapping/surfel_model.h).
/// @return the mapping (texture IDs, uv, anchored flags)
/// @throw levelset::mapping::AnchorError / TextureError / std::exception on failure
levelset::mapping::SurfelMapping applyMapping(sfl::Scene& scene,
                                              const levelset::mapping::Parameterization& param,
                                              const levelset::mapping::AnchorSet& anchors,
                                              const TexturePaths& textures,
                                              levelset::Interrupter* interrupter = nullptr);

} // namespace surfeltex::texturemap
