// Whole-model parameterization: first evolution (if needed) + projection to the sphere.
#include "levelset/mapping/pipeline.h"

#if __has_include("levelset/numerics/evolve_pipeline.h")
#include "levelset/numerics/evolve_pipeline.h"
#define SURFELTEX_HAVE_EVOLVE_PIPELINE 1
#else
#define SURFELTEX_HAVE_EVOLVE_PIPELINE 0
#endif

#include "levelset/mapping/quality.h"
#include "levelset/mapping/surfel_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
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

int first_evolution_resolution(std::size_t surfels) {
  const double scaled = 64.0 * std::sqrt(double(surfels) / 32768.0);
  return int(std::clamp(std::round(scaled), 64.0, 128.0));
}

bool first_evolution_available() { return SURFELTEX_HAVE_EVOLVE_PIPELINE != 0; }

ModelParameterization parameterize_model(const SurfelModel& model, const PipelineOptions& options,
                                         Interrupter* interrupter) {
  if (model.size() == 0) throw std::invalid_argument("the model has no surfels");
  ModelParameterization out;
  // The surface fans depend on the input surface only: built at most once, for the fold
  // counts of the star-shaped first evolution and for the repair.
  std::optional<SurfaceFans> fans;
  double seconds_fans = 0.0;
  auto surface_fans = [&]() -> const SurfaceFans& {
    if (!fans) {
      const auto t0 = std::chrono::steady_clock::now();
      fans = build_surface_fans(model.positions, model.normals, options.repair, interrupter);
      seconds_fans = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return *fans;
  };
  std::vector<double> radii = model.radii;
  if (radii.size() != model.size()) radii = estimate_radii(model.positions);
  TrackedSurface input{model.positions, model.normals, radii};
  const Vec3 c0 = options.sphere.center.value_or(centroid(model.positions));
  out.evolution.star_fraction_before = star_shaped_fraction(input, c0);
  FirstEvolution mode = options.first;
  // The harmonic, Tutte and hierarchical projections take any closed genus-0 surface: no
  // first evolution needed.
  const auto maps_the_graph = [](SphereProjection p) {
    return p == SphereProjection::Tutte || p == SphereProjection::Hierarchical;
  };
  if (mode == FirstEvolution::Auto)
    mode = out.evolution.star_fraction_before >= 1.0 || options.sphere.projection == SphereProjection::Harmonic ||
                       maps_the_graph(options.sphere.projection)
               ? FirstEvolution::None
               : FirstEvolution::StarShaped;

  if (mode == FirstEvolution::None) {
    out.tracked = input; // kept: the fallbacks map the input surface
  } else {
#if SURFELTEX_HAVE_EVOLVE_PIPELINE
    EvolveOptions eo;
    eo.stop = mode == FirstEvolution::Curvature ? StopCriterion::NonnegativeCurvature : StopCriterion::StarShaped;
    if (options.sphere.center) eo.star_center = options.sphere.center;
    eo.grid.voxel_size = options.voxel_size;
    if (options.resolution > 0)
      eo.grid.resolution = options.resolution;
    else if (options.resolution == 0 && !(options.voxel_size > 0.0))
      eo.grid.resolution = first_evolution_resolution(model.size());
    eo.max_steps = options.max_steps;
    eo.interrupter = interrupter;
    EvolveResult r;
    if (mode == FirstEvolution::StarShaped) {
      // Chunked: check star-shapedness every `check_every` steps and stop at max_steps
      // wherever the surface is (thin parts held by the topology constraint may never get
      // star-shaped); the repair on the sphere takes care of what is left. Meanwhile keep
      // the state whose projection folds least: on such parts the tracked surfels crowd
      // and cross as the flow goes on, so later is not better.
      const std::int64_t chunk = std::max<std::int64_t>(options.check_every, 1);
      auto count_folds = [&](const EvolveResult& state) {
        const Parameterization p = parameterize(TrackedSurface{state.positions, state.normals}, options.sphere);
        const std::vector<std::uint8_t> folded = find_folds(surface_fans(), p.directions);
        return static_cast<std::size_t>(std::count(folded.begin(), folded.end(), std::uint8_t{1}));
      };
      eo.stop = StopCriterion::Steps;
      eo.stop_steps = std::min(chunk, options.max_steps);
      r = evolve_surfels(model.positions, model.normals, radii, eo);
      double seconds_evolve = r.stats.seconds_evolve;
      std::vector<Vec3> best_positions = r.positions, best_normals = r.normals;
      std::size_t best_folds = count_folds(r);
      std::int64_t best_steps = r.stats.steps, checks_without_gain = 0;
      double best_time = r.stats.time, best_star = r.stats.star_fraction;
      while (r.stats.star_fraction < 1.0 && r.stats.steps < options.max_steps &&
             (options.fold_patience <= 0 || checks_without_gain < options.fold_patience)) {
        eo.stop_steps = std::min(r.stats.steps + chunk, options.max_steps);
        const double seconds_sdf = r.stats.seconds_sdf;
        EvolveResult next =
            continue_evolution(std::move(*r.level_set), std::move(r.surfels), r.stats.steps, r.stats.time, eo);
        seconds_evolve += next.stats.seconds_evolve;
        next.stats.seconds_sdf = seconds_sdf;
        r = std::move(next);
        const std::size_t folds = count_folds(r);
        // A star-shaped state always wins: radial projection is one-to-one there, and the
        // repair unfolds what the tracking crossed (triceratops: 247 flips from its star-shaped
        // state at step 60, 833 from the fewest-folds state at step 20).
        if (folds < best_folds || r.stats.star_fraction >= 1.0) {
          best_folds = folds;
          best_positions = r.positions;
          best_normals = r.normals;
          best_steps = r.stats.steps;
          best_time = r.stats.time;
          best_star = r.stats.star_fraction;
          checks_without_gain = 0;
        } else {
          ++checks_without_gain;
        }
      }
      out.evolution.steps_run = r.stats.steps;
      out.evolution.folded_kept = best_folds;
      r.positions = std::move(best_positions);
      r.normals = std::move(best_normals);
      r.stats.steps = best_steps;
      r.stats.time = best_time;
      r.stats.seconds_evolve = seconds_evolve;
      r.stats.stop_reached = best_star >= 1.0;
    } else {
      r = evolve_surfels(model.positions, model.normals, radii, eo);
      out.evolution.steps_run = r.stats.steps;
    }
    out.tracked.positions = std::move(r.positions);
    out.tracked.normals = std::move(r.normals);
    out.tracked.radii = std::move(radii);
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
  const auto t0 = std::chrono::steady_clock::now();
  ProjectionStats projection_stats;
  auto record_stats = [&](SphereProjection projection) {
    if (projection == SphereProjection::Harmonic) out.harmonic = projection_stats.harmonic;
    if (projection == SphereProjection::Tutte) out.tutte = projection_stats.tutte;
    if (projection == SphereProjection::Hierarchical) out.hierarchical = projection_stats.hierarchical;
  };
  // The fans are the input surface's: they serve the Tutte and hierarchical projections only
  // when the tracked surface is the input itself.
  const bool tracked_is_input = mode == FirstEvolution::None;
  out.param = parameterize(out.tracked, options.sphere, interrupter, &projection_stats,
                           tracked_is_input && maps_the_graph(options.sphere.projection) ? &surface_fans()
                                                                                         : nullptr);
  record_stats(options.sphere.projection);
  out.seconds_projection = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto repair = [&](Parameterization& param) {
    if (interrupter != nullptr) interrupter->start("repair");
    RepairStats stats = repair_foldovers(surface_fans(), param.directions, options.repair, interrupter);
    if (interrupter != nullptr) interrupter->end();
    return stats;
  };
  // Judged on the directions as the file stores them (float angles): a map that crowds a thin
  // part below their precision (camel's legs under the Tutte embedding) puts surfels on one
  // direction there, and is then not one-to-one whatever its folds (duplicate surfels aside).
  auto judge_as_stored = [&](SphereProjection projection, const Parameterization& param) {
    Parameterization stored = param;
    round_to_stored(stored);
    const std::vector<std::uint8_t> folded = find_folds(surface_fans(), stored.directions);
    const auto folds = static_cast<std::size_t>(std::count(folded.begin(), folded.end(), std::uint8_t{1}));
    return FallbackOutcome{projection, folds, coincident_directions(stored.directions, model.positions), false, {}};
  };
  auto better = [](const FallbackOutcome& a, const FallbackOutcome& b) {
    return a.coincident != b.coincident ? a.coincident < b.coincident : a.folded < b.folded;
  };
  if (options.repair_folds) out.repair = repair(out.param);
  FallbackOutcome best = judge_as_stored(options.sphere.projection, out.param);

  // The fallbacks map the input surface (a first evolution only serves the chosen projection).
  auto map_input = [&](SphereProjection projection) {
    ParameterizationOptions fallback_options = options.sphere;
    fallback_options.projection = projection;
    Parameterization p = parameterize(input, fallback_options, interrupter, &projection_stats,
                                      maps_the_graph(projection) ? &surface_fans() : nullptr);
    record_stats(projection);
    return p;
  };
  std::vector<SphereProjection> fallbacks;
  if (options.tutte_fallback) fallbacks.push_back(SphereProjection::Tutte);
  if (options.hierarchical_fallback) fallbacks.push_back(SphereProjection::Hierarchical);
  if (options.harmonic_fallback) fallbacks.push_back(SphereProjection::Harmonic);
  for (const SphereProjection projection : fallbacks) {
    if (best.folded == 0 && best.coincident == 0) break;
    if (projection == options.sphere.projection) continue;
    const auto t1 = std::chrono::steady_clock::now();
    Parameterization candidate;
    try {
      candidate = map_input(projection);
    } catch (const Cancelled&) {
      throw;
    } catch (const std::runtime_error& e) { // the model defeats this projection, not the user's settings
      if (interrupter != nullptr) interrupter->end();
      out.fallbacks.push_back({projection, 0, 0, false, e.what()});
      continue;
    }
    out.seconds_projection += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    RepairStats candidate_repair;
    if (options.repair_folds) candidate_repair = repair(candidate);
    FallbackOutcome outcome = judge_as_stored(projection, candidate);
    if (better(outcome, best)) {
      for (FallbackOutcome& earlier : out.fallbacks) earlier.kept = false;
      outcome.kept = true;
      best = outcome;
      candidate_repair.seconds += out.repair.seconds;
      out.param = std::move(candidate);
      out.repair = candidate_repair;
    } else {
      out.repair.seconds += candidate_repair.seconds;
    }
    out.fallbacks.push_back(outcome);
  }
  out.repair.seconds += seconds_fans; // the fans are part of the repair's cost
  return out;
}

} // namespace levelset::mapping
