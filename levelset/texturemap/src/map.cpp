#include "levelset/texturemap/map.h"

#include "levelset/base/error.h"
#include "levelset/surfels/sfl_bridge.h"

#include <string>

namespace levelset::texturemap {

MapResult map_textures(const surfels::SurfelCloud& cloud, const spheremap::Parameterization& param,
                       const AnchorSet& anchors, const TextureSet& textures, const MapOptions& options,
                       Interrupter* interrupter) {
  if (param.size() != cloud.size())
    throw bad_input("the parameterization has " + std::to_string(param.size()) + " surfels, the model " +
                    std::to_string(cloud.size()));
  const std::vector<ResolvedAnchor> resolved = resolve_anchors(anchors, cloud.positions, options.anchors);
  for (const ResolvedAnchor& a : resolved)
    if (!textures.has(a.texture))
      throw bad_input("anchors use texture " + std::to_string(a.texture) + " but no image is loaded for it (give " +
                      std::to_string(a.texture) + "=IMAGE)");
  MapResult result;
  result.anchors = resolved.size();
  result.mapping = map_coordinates(param, resolved, &cloud.positions, interrupter);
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
