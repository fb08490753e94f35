#pragma once
/// @file pipeline.h
/// @brief Whole-model parameterization: first evolution (levelset/evolve_pipeline.h:
/// curvature flow with surfel tracking) followed by the second evolution to the sphere
/// (parameterization.h). What `surfeltex parameterize` and the viewer call.
///
/// @code
///   levelset::mapping::SurfelModel model = levelset::mapping::surfels_from_scene(sfl::read_file("bunny.sfl"));
///   levelset::mapping::PipelineOptions opt;            // auto first evolution, radial projection
///   auto result = levelset::mapping::parameterize_model(model, opt, &progress);
///   levelset::mapping::store_parameterization(scene, result.param);
/// @endcode

#include "levelset/numerics/grid_geometry.h"
#include "levelset/base/interrupter.h"
#include "levelset/mapping/parameterization.h"
#include "levelset/mapping/repair.h"
#include "levelset/mapping/surfel_model.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace levelset::mapping {

enum class FirstEvolution {
  Auto,       ///< None if the model is already star-shaped about its centroid or the projection is
              ///< harmonic or tutte, else StarShaped
  None,       ///< identity: the surfels themselves (convex / star-shaped input)
  Curvature,  ///< mean curvature flow until mean curvature >= 0 at every tracked surfel (the method's criterion)
  StarShaped, ///< mean curvature flow until n . (x - c) > 0 at every tracked surfel (radial projection one-to-one)
};
[[nodiscard]] std::string_view to_string(FirstEvolution f);             ///< "auto", "none", "curvature", "star"
[[nodiscard]] FirstEvolution first_evolution_from_string(std::string_view); ///< @throw std::invalid_argument

struct PipelineOptions {
  FirstEvolution first = FirstEvolution::Auto;
  ParameterizationOptions sphere;  ///< second evolution and frame (default: radial, +Z pole, +X zero)
  /// Grid cells along the longest axis; 0: first_evolution_resolution() of the model;
  /// -1: the evolution's heuristic from the surfel radii (much finer and slower).
  int resolution = 0;
  double voxel_size = 0.0;         ///< grid spacing, if > 0 (resolution > 0 takes precedence)
  std::int64_t max_steps = 2000;   ///< step limit of the first evolution
  /// Star-shaped first evolution: steps between two star-shapedness checks of the chunked run;
  /// after `max_steps` the evolution stops where it is (the repair handles what is left)
  /// instead of failing.
  std::int64_t check_every = 10;
  /// Star-shaped first evolution: at every check the tracked surfels are also projected and
  /// their fold-overs counted (find_folds, surfels only); the run keeps the state with the
  /// fewest and stops once `fold_patience` checks in a row brought no improvement. Thin
  /// parts held back by the topology constraint never get star-shaped, and their tracked
  /// surfels crowd and cross the longer the flow runs; 0 = run to star-shaped / max_steps.
  std::int64_t fold_patience = 20;
  /// Fold-over repair on the sphere after the projection (repair.h); surfels only, no mesh.
  bool repair_folds = true;
  RepairOptions repair;
  /// When the chosen projection (after the repair) leaves folded surfels, the input surface is
  /// also mapped by the fallbacks below, in this order, each repaired, until one leaves none;
  /// the state with the fewest surfels on one direction, then folding fewest surfels, is kept,
  /// both counted on the directions as stored (float angles), where a crowded part collapses.
  /// Tutte embedding of the surfel graph (tutte_embedding.h), cheap (bunny: 0.9 s): bunny 813
  /// flipped mesh triangles by the flow, 0 by it; it crowds long thin parts (camel: 14 alone,
  /// all under 1e-7 rad).
  bool tutte_fallback = true;
  /// Coarse-to-fine embedding of the same graph (hierarchical_embedding.h): no part crowded,
  /// so one-to-one as stored where the Tutte embedding is not (camel: 0 surfels on one
  /// direction against 2694), at the price of angle distortion there.
  bool hierarchical_fallback = true;
  /// Harmonic projection (harmonic_projection.h). It never folds in exact arithmetic, but it
  /// tears where field lines part around a saddle of the field, so neither wins everywhere
  /// (camel: 5719 flipped mesh triangles by the flow, 1044 by the field lines; spot: 0 and 123).
  bool harmonic_fallback = true;
};

/// Figures of the first evolution (zeros / false when it did not run).
struct FirstEvolutionStats {
  bool ran = false;
  FirstEvolution mode = FirstEvolution::None; ///< what actually ran
  std::int64_t steps = 0;
  double time = 0.0;           ///< evolution time reached
  GridGeometry grid;
  double seconds_sdf = 0.0;
  double seconds_evolve = 0.0;
  bool stop_reached = true;
  double min_curvature = 0.0;
  double star_fraction_before = 0.0; ///< of the input surfels about their centroid
  double star_fraction_after = 0.0;  ///< of the tracked surfels about their centroid
  std::int64_t steps_run = 0;        ///< steps evolved; `steps` is the kept (fewest folds) state
  std::size_t folded_kept = 0;       ///< fold-overs of the kept state before the repair
};

struct FallbackOutcome {
  SphereProjection projection = SphereProjection::Harmonic;
  std::size_t folded = 0;     ///< folded surfels of its result after its repair, as stored (0 if it failed)
  std::size_t coincident = 0; ///< surfels on the same direction as another, as stored (fewest wins first)
  bool kept = false;
  /// Why the fallback could not map the model (a degenerate neighbour graph, a solver that
  /// did not converge); empty if it ran. A failed fallback is never kept and the run goes on.
  std::string error;
};

struct ModelParameterization {
  Parameterization param;
  RepairStats repair;       ///< zeros when options.repair_folds is off
  double seconds_projection = 0.0;
  TrackedSurface tracked;   ///< the first evolution's output (the input itself for None)
  FirstEvolutionStats evolution;
  std::optional<HarmonicStats> harmonic; ///< figures of SphereProjection::Harmonic (chosen or fallback)
  std::optional<TutteStats> tutte;       ///< figures of SphereProjection::Tutte (chosen or fallback)
  std::optional<HierarchicalStats> hierarchical; ///< figures of SphereProjection::Hierarchical (chosen or fallback)
  /// The fallbacks that ran, in order: folded surfels of each result (after its repair), and
  /// whether it was kept (at most one is; none if the chosen projection's result folds least).
  std::vector<FallbackOutcome> fallbacks;
};

/// The first evolution's default grid: 64 cells along the longest axis, more for densely
/// sampled models, 64 sqrt(surfels / 32768) up to 128. Where one voxel spans many surfel
/// spacings, their projection onto the coarse zero level set crosses neighbours (igea,
/// 134k surfels: 3 flipped triangles at 64 cells, 1 at 117, none at 128); the flow's cost
/// grows with the fourth power of the resolution (steps ~ 1/h^2, band ~ 1/h^2), so sparse
/// models keep 64.
[[nodiscard]] int first_evolution_resolution(std::size_t surfels);

/// True if this build has the level-set first evolution (levelset/evolve_pipeline.h).
[[nodiscard]] bool first_evolution_available();

/// Runs the first and second evolution on a model.
/// @throw std::invalid_argument on bad input, std::runtime_error if the evolution fails
///        (or is requested but not available), levelset::Cancelled on cancellation
[[nodiscard]] ModelParameterization parameterize_model(const SurfelModel& model, const PipelineOptions& options = {},
                                                       Interrupter* interrupter = nullptr);

} // namespace levelset::mapping
