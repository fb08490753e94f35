// Whole-model parameterization: first evolution (if needed) + projection to the sphere.
#include "levelset/mapping/pipeline.h"

#if __has_include("levelset/evolve_pipeline.h")
#include "levelset/evolve_pipeline.h"
#define SURFELTEX_HAVE_EVOLVE_PIPELINE 1
#else
#define SURFELTEX_HAVE_EVOLVE_PIPELINE 0
#endif

#include <stdexcept>

namespace levelset::mapping {

std::string_view to_string(FirstEvolution f) {
  switch (f) {
  case FirstEvolution::Auto: return "auto";
  case FirstEvolution::None: return "none";
  case FirstEvolution::Curvature: return "curvature";
  case FirstEvolution::StarShaped: return "star";
  }
  throw std::invalid_argument("unknown first evolution");
}

FirstEvolution first_evolution_from_string(std::string_view s) {
  if (s == "auto") return FirstEvolution::Auto;
  if (s == "none") return FirstEvolution::None;
  if (s == "curvature" || s == "nonnegative-curvature") return FirstEvolution::Curvature;
  if (s == "star" || s == "star-shaped") return FirstEvolution::StarShaped;
  throw std::invalid_argument("unknown first evolution '" + std::string(s) + "' (auto, none, curvature, star)");
}

bool first_evolution_available() { return SURFELTEX_HAVE_EVOLVE_PIPELINE != 0; }

ModelParameterization parameterize_model(const SurfelModel& model, const PipelineOptions& options,
                                         Interrupter* interrupter) {
  if (model.size() == 0) throw std::invalid_argument("the model has no surfels");
  ModelParameterization out;
  TrackedSurface input{model.positions, model.normals};
  const Vec3 c0 = options.sphere.center.value_or(centroid(model.positions));
  out.evolution.star_fraction_before = star_shaped_fraction(input, c0);
  FirstEvolution mode = options.first;
  if (mode == FirstEvolution::Auto)
    mode = out.evolution.star_fraction_before >= 1.0 ? FirstEvolution::None : FirstEvolution::StarShaped;

  if (mode == FirstEvolution::None) {
    out.tracked = std::move(input);
  } else {
#if SURFELTEX_HAVE_EVOLVE_PIPELINE
    EvolveOptions eo;
    eo.stop = mode == FirstEvolution::Curvature ? StopCriterion::NonnegativeCurvature : StopCriterion::StarShaped;
    if (options.sphere.center) eo.star_center = options.sphere.center;
    eo.grid.resolution = options.resolution;
    eo.grid.voxel_size = options.voxel_size;
    eo.max_steps = options.max_steps;
    eo.interrupter = interrupter;
    std::vector<double> radii = model.radii;
    if (radii.size() != model.size()) radii = estimate_radii(model.positions);
    EvolveResult r = evolve_surfels(model.positions, model.normals, radii, eo);
    out.tracked.positions = std::move(r.positions);
    out.tracked.normals = std::move(r.normals);
    out.evolution.ran = true;
    out.evolution.steps = r.stats.steps;
    out.evolution.time = r.stats.time;
    out.evolution.grid = r.stats.grid;
    out.evolution.seconds_sdf = r.stats.seconds_sdf;
    out.evolution.seconds_evolve = r.stats.seconds_evolve;
    out.evolution.stop_reached = r.stats.stop_reached;
    out.evolution.min_curvature = r.stats.min_curvature;
#else
    throw std::runtime_error("the level-set first evolution is not available in this build; use --first-evolution "
                             "none (radial projection needs a star-shaped model)");
#endif
  }
  out.evolution.mode = mode;
  const Vec3 c1 = options.sphere.center.value_or(centroid(out.tracked.positions));
  out.evolution.star_fraction_after = star_shaped_fraction(out.tracked, c1);
  out.param = parameterize(out.tracked, options.sphere, interrupter);
  return out;
}

} // namespace levelset::mapping
