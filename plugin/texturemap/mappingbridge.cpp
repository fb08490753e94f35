#include "mappingbridge.h"

#if __has_include(<levelset/mapping/pipeline.h>)
#include <levelset/mapping/pipeline.h>
#define SURFELTEX_TEXTUREMAP_PIPELINE 1
#else
#define SURFELTEX_TEXTUREMAP_PIPELINE 0
#endif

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
#if SURFELTEX_TEXTUREMAP_PIPELINE
  // First evolution (automatic: none for star-shaped models, else curvature flow until
  // star-shaped) + second evolution to the sphere, as `surfeltex parameterize` runs it.
  lm::PipelineOptions pipeline;
  pipeline.sphere = options;
  return lm::parameterize_model(model, pipeline, interrupter).param;
#else
  // Without the pipeline: the identity first evolution, valid for star-shaped models.
  levelset::check_interrupt(interrupter, 0.0);
  return lm::parameterize(lm::TrackedSurface{model.positions, model.normals}, options, interrupter);
#endif
}

lm::SurfelMapping applyMapping(sfl::Scene& scene, const lm::Parameterization& param,
                               const lm::AnchorSet& anchors, const TexturePaths& textures,
                               levelset::Interrupter* interrupter) {
  const lm::SurfelModel model = lm::surfels_from_scene(scene);
  if (param.size() != model.size())
    throw std::invalid_argument("the parameterization does not match the model's surfel count");
  const std::vector<lm::ResolvedAnchor> resolved = lm::resolve_anchors(anchors, model.positions);
  for (const lm::ResolvedAnchor& a : resolved)
    if (textures[std::size_t(a.texture)].empty())
      throw lm::TextureError("anchors use texture " + std::to_string(a.texture) +
                             " but no image is loaded for it");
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
