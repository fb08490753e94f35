#include "levelset/texturemap/map.h"

#include "levelset/base/error.h"
#include "levelset/surfels/sfl_bridge.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <string>

namespace levelset::texturemap {

MapResult map_textures(const surfels::SurfelCloud& cloud, const spheremap::Parameterization& param,
                       const AnchorSet& anchors, const TextureSet& textures, const MapOptions& options,
                       Interrupter* interrupter) {
  if (param.size() != cloud.size())
    throw bad_input("the parameterization has " + std::to_string(param.size()) + " surfels, the model " +
                    std::to_string(cloud.size()));
  for (std::size_t i = 0; i < param.size(); ++i) { // a NaN stored angle would map to black with no word
    const double len = glm::length(param.directions[i]);
    if (!std::isfinite(len) || std::abs(len - 1.0) > 1e-3)
      throw bad_input("no valid sphere direction (its stored angles are not finite); parameterize the model again",
                      {.surfel = i});
  }
  const std::vector<ResolvedAnchor> resolved = resolve_anchors(anchors, cloud.positions, options.anchors);
  check_anchor_layout(resolved, param.directions);
  for (const ResolvedAnchor& a : resolved)
    if (!textures.has(a.texture))
      throw bad_input("anchors use texture " + std::to_string(a.texture) + " but no image is loaded for it (give " +
                      std::to_string(a.texture) + "=IMAGE)");
  MapResult result;
  result.anchors = resolved.size();
  result.mapping = map_coordinates(param, resolved, &cloud.positions, interrupter);
  PatchMapOptions patches = options.patches;
  for (int id = 0; id < kMaxTextures; ++id) {
    auto& choice = patches.per_texture[std::size_t(id)];
    if (const auto named = anchors.patch_maps.find(id); !choice && named != anchors.patch_maps.end())
      choice = named->second;
    const glm::ivec2 size = textures.size(id);
    if (size.x > 0 && size.y > 0) patches.aspects[std::size_t(id)] = double(size.x) / double(size.y);
  }
  result.patches = apply_patch_maps(cloud.positions, cloud.normals, param, resolved, patches, result.mapping,
                                    interrupter);
  std::vector<Vec2> footprints;
  if (textures.options().filter == TextureFilter::Mipmap) {
    if (interrupter != nullptr) interrupter->start("footprints");
    footprints = texture_footprints(cloud.positions, cloud.radii, result.mapping);
    if (interrupter != nullptr) interrupter->end();
  }
  result.colours = lookup_colours(result.mapping, textures, footprints, cloud.colours, interrupter);
  return result;
}

void store_result(sfl::Scene& scene, const MapResult& result) {
  surfels::store_texture_mapping(scene, result.mapping.texture, result.mapping.uv, result.colours);
}

} // namespace levelset::texturemap
