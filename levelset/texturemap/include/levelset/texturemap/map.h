#pragma once
/// @file map.h
/// @brief The map stage as one call: anchors bound to surfels, their triangulations, every
/// surfel's texture ID and (u, v), its footprint in texture space and its colour. What
/// `surfeltex map` / `run` and the viewer's texture-mapping plug-in call.
///
/// @code
///   levelset::texturemap::TextureSet textures({.wrap = TextureWrap::Repeat});
///   textures.load(0, "earth.jpg");
///   const auto result = levelset::texturemap::map_textures(cloud, param, anchors, textures);
///   levelset::texturemap::store_result(scene, result);  // TEXTURE_UV, DIFFUSE_COLOR, FLAGS
/// @endcode

#include "levelset/base/interrupter.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/surfels/cloud.h"
#include "levelset/texturemap/anchors.h"
#include "levelset/texturemap/patch_map.h"
#include "levelset/texturemap/texture_mapper.h"
#include "levelset/texturemap/textures.h"

#include <sfl/scene.h>

#include <cstddef>
#include <vector>

namespace levelset::texturemap {

struct MapOptions {
  AnchorResolveOptions anchors; ///< how position anchors snap to surfels
  /// Each patch's map: `patches.per_texture`, else the anchor set's "patch_map", else
  /// `patches.mode`. Its aspects are taken from the loaded images.
  PatchMapOptions patches;
};

struct MapResult {
  SurfelMapping mapping;     ///< texture ID, (u, v) and anchored flag per surfel
  std::vector<Vec3> colours; ///< looked-up sRGB colour per surfel
  std::size_t anchors = 0;   ///< anchors resolved
  std::vector<PatchReport> patches; ///< per texture with anchors: the patch map used, its distortion
};

/// Maps the textures onto the cloud: resolve_anchors -> map_coordinates -> apply_patch_maps -> texture_footprints
/// (for TextureFilter::Mipmap) -> lookup_colours. Surfels in no anchor triangle of a loaded
/// texture keep the texture-0 default coordinates; where texture 0 is not loaded, their own
/// colour (mid grey without one).
/// @throw Error (BadInput) for anchors on no surfel, a texture with 1 or 2 anchors or
///        degenerate ones, anchors on a texture that is not loaded, a parameterization of
///        another size; Cancelled
[[nodiscard]] MapResult map_textures(const surfels::SurfelCloud& cloud, const spheremap::Parameterization& param,
                                     const AnchorSet& anchors, const TextureSet& textures,
                                     const MapOptions& options = {}, Interrupter* interrupter = nullptr);

/// Stores a result in the scene the cloud came from (surfels::store_texture_mapping).
void store_result(sfl::Scene& scene, const MapResult& result);

} // namespace levelset::texturemap
