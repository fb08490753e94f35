#include "mappingbridge.h"

#include <stdexcept>

namespace surfeltex::texturemap {

namespace lm = levelset::mapping;

lm::Parameterization computeParameterization(const sfl::Scene& scene,
                                             const lm::ParameterizationOptions& options,
                                             bool reuseStored, bool* reused,
                                             levelset::Interrupter* interrupter) {
  const lm::SurfelModel model = lm::surfels_from_scene(scene);
  if (reused) *reused = false;
  if (reuseStored && lm::has_parameterization(scene)) {
    if (reused) *reused = true;
    return lm::load_parameterization(scene, model, options);
  }
  if (interrupter) interrupter->start("first evolution");
  // First evolution: the library's documented identity for star-shaped / convex models
  // (see levelset/mapping/parameterization.h). A non-star-shaped model needs the curvature
  // flow pipeline, which levelset does not export yet.
  lm::TrackedSurface tracked{model.positions, model.normals};
  levelset::check_interrupt(interrupter, 0.0);
  if (interrupter) interrupter->end();
  return lm::parameterize(tracked, options, interrupter);
}

lm::SurfelMapping applyMapping(sfl::Scene& scene, const lm::Parameterization& param,
                               const lm::AnchorSet& anchors, const TexturePaths& textures,
                               levelset::Interrupter* interrupter) {
  const lm::SurfelModel model = lm::surfels_from_scene(scene);
  if (param.size() != model.size())
    throw std::invalid_argument("the parameterization does not match the model's surfel count");
  const std::vector<lm::ResolvedAnchor> resolved = lm::resolve_anchors(anchors, model.positions);
  lm::SurfelMapping mapping = lm::map_coordinates(param, resolved, &model.positions, interrupter);
  lm::TextureSet set;
  for (int id = 0; id < lm::kMaxTextures; ++id)
    if (!textures[std::size_t(id)].empty()) set.load(id, textures[std::size_t(id)]);
  const std::vector<lm::Vec2> footprints =
      lm::texture_footprints(model.positions, model.radii, mapping);
  const std::vector<glm::dvec3> colours =
      lm::lookup_colours(mapping, set, footprints, model.colours, interrupter);
  lm::store_mapping(scene, mapping, colours);
  return mapping;
}

} // namespace surfeltex::texturemap
