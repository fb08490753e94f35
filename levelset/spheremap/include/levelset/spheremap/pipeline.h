#pragma once
/// @file pipeline.h
/// @brief Whole-model parameterization: first evolution (levelset/evolve_pipeline.h:
/// curvature flow with surfel tracking) followed by the second evolution to the sphere
/// (parameterization.h). What `surfeltex parameterize` and the viewer call.
///
/// @code
///   sfl::Scene scene = sfl::read_file("bunny.sfl");
///   const levelset::surfels::SurfelCloud cloud = levelset::surfels::cloud_from_scene(scene);
///   levelset::spheremap::PipelineOptions opt;          // auto first evolution, radial projection
///   auto result = levelset::spheremap::parameterize_model(cloud, opt, &progress);
///   levelset::surfels::store_directions(scene, result.param.directions);
/// @endcode

#include "levelset/numerics/grid_geometry.h"
#include "levelset/base/interrupter.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/spheremap/repair.h"
#include "levelset/surfelgraph/fans.h"
#include "levelset/surfelgraph/surface_check.h"
#include "levelset/surfels/cloud.h"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace levelset::spheremap {

enum class FirstEvolution {
  Auto,       ///< None if the model is already star-shaped about its centroid or the projection is
              ///< harmonic or tutte, else StarShaped
  None,       ///< identity: the surfels themselves (convex / star-shaped input)
  Curvature,  ///< mean curvature flow until mean curvature >= 0 at every tracked surfel (the method's criterion)
  StarShaped, ///< mean curvature flow until n . (x - c) > 0 at every tracked surfel (radial projection one-to-one)
};
/// "auto", "none", "curvature", "star".
[[nodiscard]] std::span<const EnumName<FirstEvolution>> first_evolution_names();
[[nodiscard]] std::string_view to_string(FirstEvolution f);
[[nodiscard]] FirstEvolution first_evolution_from_string(std::string_view); ///< @throw Error (Usage)
[[nodiscard]] std::string_view description(FirstEvolution f);

struct PipelineOptions {
  FirstEvolution first = FirstEvolution::Auto;
  ParameterizationOptions sphere;  ///< second evolution and frame (default: radial, automatic pole and zero)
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
  /// their folds counted (count_folds); the run keeps the state with the fewest and stops once
  /// `fold_patience` checks in a row brought no improvement. Thin parts held back by the
  /// topology constraint never get star-shaped, and their tracked surfels crowd and cross the
  /// longer the flow runs; 0 = run to star-shaped / max_steps.
  std::int64_t fold_patience = 20;
  /// Fold-over repair on the sphere after each projection (repair.h).
  bool repair_folds = true;
  RepairOptions repair;
  surfelgraph::FanOptions fans; ///< the surface fans of the fold test, the repair and the graph embeddings
  /// A model that is not one closed genus-0 surface (surfelgraph::check_surface: several
  /// components, handles, holes, too few surfels, all on a line or a plane) is refused before
  /// any work unless this is set; it then maps with the folds and tears such a model must have.
  bool allow_open = false;
  surfelgraph::SurfaceCheckOptions surface_check;
  /// When the chosen projection (after its repair) is not one-to-one, the input surface is
  /// mapped by these in turn, each repaired, until one is (see choose_parameterization()).
  /// The Tutte embedding is cheap but crowds long thin parts; the hierarchical embedding does
  /// not crowd them, at the price of angle distortion; the harmonic projection never folds in
  /// exact arithmetic but tears where field lines part around a saddle of the field.
  std::vector<SphereProjection> fallbacks{SphereProjection::Tutte, SphereProjection::Hierarchical,
                                          SphereProjection::Harmonic};
  int threads = 0; ///< > 0: set_thread_count(threads) first; the result is the same for every count
};

/// Figures of the first evolution (zeros / false when it did not run).
struct FirstEvolutionStats {
  bool ran = false;
  FirstEvolution mode = FirstEvolution::None; ///< what actually ran
  std::int64_t steps = 0;
  double time = 0.0;           ///< evolution time reached
  numerics::GridGeometry grid;
  double seconds_sdf = 0.0;
  double seconds_evolve = 0.0;
  bool stop_reached = true;
  double min_curvature = 0.0;
  double star_fraction_before = 0.0; ///< of the input surfels about their centroid
  double star_fraction_after = 0.0;  ///< of the tracked surfels about their centroid
  std::int64_t steps_run = 0;        ///< steps evolved; `steps` is the kept (fewest folds) state
  std::size_t folded_kept = 0;       ///< folds of the kept state before the repair
};

/// How a candidate's map is judged, on its directions as stored (float angles, where a part
/// crowded below their precision collapses): fewest surfels on another's direction first (a
/// duplicate surfel aside), then fewest folded surfels.
struct Judgement {
  std::size_t coincident = 0;
  std::size_t folded = 0;
  [[nodiscard]] bool one_to_one() const { return coincident == 0 && folded == 0; }
  [[nodiscard]] bool better_than(const Judgement& other) const {
    return coincident != other.coincident ? coincident < other.coincident : folded < other.folded;
  }
};

struct FallbackOutcome {
  SphereProjection projection = SphereProjection::Harmonic;
  std::size_t folded = 0;     ///< folded surfels of its result after its repair, as stored (0 if it failed)
  std::size_t coincident = 0; ///< surfels on the same direction as another, as stored
  bool kept = false;
  /// Why the fallback could not map the model (a degenerate neighbour graph, a solver that
  /// did not converge); empty if it ran. A failed fallback is never kept and the run goes on.
  std::string error;
};

struct ModelParameterization {
  surfelgraph::SurfaceCheck surface; ///< what the surface check found (before any work)
  double seconds_check = 0.0;
  /// The map kept, its directions rounded to what an SFL file stores
  /// (surfels::round_to_stored), so this run measures and maps what every later one reads.
  Parameterization param;
  RepairStats repair;       ///< of the map kept (zeros when options.repair_folds is off)
  double seconds_projection = 0.0;
  TrackedSurface tracked;   ///< the first evolution's output (the input itself for None)
  FirstEvolutionStats evolution;
  std::optional<HarmonicStats> harmonic; ///< figures of SphereProjection::Harmonic (chosen or fallback)
  std::optional<TutteStats> tutte;       ///< figures of SphereProjection::Tutte (chosen or fallback)
  std::optional<HierarchicalStats> hierarchical; ///< figures of SphereProjection::Hierarchical (chosen or fallback)
  /// The fallbacks that ran, in order, each judged; at most one is kept (none if the chosen
  /// projection's map was judged best).
  std::vector<FallbackOutcome> fallbacks;
};

/// The first evolution's default grid: 64 cells along the longest axis, more for densely
/// sampled models, 64 sqrt(surfels / 32768) up to 128. Where one voxel spans many surfel
/// spacings, their projection onto the coarse zero level set crosses neighbours; the flow's
/// cost grows with the fourth power of the resolution (steps ~ 1/h^2, band ~ 1/h^2), so
/// sparse models keep 64.
[[nodiscard]] int first_evolution_resolution(std::size_t surfels);

/// Refuses, before any work, a model with a position, normal or radius that is not finite
/// or a zero normal (naming the surfel), and options out of range: a sphere centre that is not
/// finite or outside the model's bounding box, steps or a resolution below their minimum.
/// @throw Error (BadInput) for the model, (Usage) for the options
void validate_inputs(const surfels::SurfelCloud& model, const PipelineOptions& options);

/// Refuses a closed model whose normals point inward (all flipped): outward normals enclose a
/// positive volume. O(n), so it fails at once where the flow would run the wrong way.
/// @throw Error (BadInput)
void check_orientation(const surfels::SurfelCloud& model);

/// Runs the first and second evolution on a model: validate_inputs(), the surface check
/// (refused unless options.allow_open), check_orientation() of a closed model, the chosen projection on the first evolution's
/// surface, then, while the best map is not one-to-one, each fallback on the input surface;
/// every map repaired and judged (Judgement), the best kept.
/// @throw Error (BadInput) on bad input or a model that is not one closed genus-0 surface,
/// (Usage) on bad options, Cancelled
[[nodiscard]] ModelParameterization parameterize_model(const surfels::SurfelCloud& model,
                                                       const PipelineOptions& options = {},
                                                       Interrupter* interrupter = nullptr);

} // namespace levelset::spheremap
