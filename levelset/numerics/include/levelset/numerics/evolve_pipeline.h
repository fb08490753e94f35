#pragma once
/// @file evolve_pipeline.h
/// @brief The first evolution of the method, end to end: oriented surfels -> grid bounds ->
/// SurfelSdf -> narrow-band LevelSet -> Evolution with a SurfelTracker, until a stop
/// criterion holds. The result is every surfel's tracked position, normal and curvature.
///
/// @code
///   levelset::numerics::EvolveOptions opt;                       // mean curvature flow (b = 1),
///   opt.stop = levelset::numerics::StopCriterion::NonnegativeCurvature;  // topology preserved
///   levelset::numerics::EvolveResult r = levelset::numerics::evolve_surfels(positions, normals, radii, opt);
///   // r.positions[i], r.normals[i], r.curvatures[i] for surfel i; r.stats.steps ...
/// @endcode

#include "levelset/numerics/evolution.h"
#include "levelset/numerics/grid_bounds.h"
#include "levelset/base/interrupter.h"
#include "levelset/numerics/level_set.h"
#include "levelset/numerics/surfel_sdf.h"
#include "levelset/numerics/surfel_tracker.h"

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace levelset::numerics {

/// When the evolution stops.
enum class StopCriterion {
  Time,                 ///< at time `stop_time` (the last step is shortened)
  Steps,                ///< after `stop_steps` steps
  NonnegativeCurvature, ///< mean curvature >= -curvature_tolerance / h at every tracked surfel
  StarShaped,           ///< n . (x - c) > 0 at every tracked surfel (c: star_center or centroid)
};
/// "time", "steps", "nonnegative-curvature", "star-shaped".
[[nodiscard]] const char* to_string(StopCriterion c);
/// Inverse of to_string(). @throw levelset::Error (Usage) on an unknown name.
[[nodiscard]] StopCriterion stop_criterion_from_string(std::string_view name);

struct EvolveOptions {
  GridBoundsOptions grid;    ///< spacing (voxel size / resolution / heuristic) and extent
  SurfelSdfOptions sdf;      ///< the initial SDF from the surfels
  SurfelTrackerOptions tracker;
  /// Motion, accuracy, CFL, reinitialisation, threads. Defaults of the pipeline:
  /// mean curvature flow with b = 1 and topology preservation on.
  EvolutionOptions evolution = default_evolution_options();
  double band_half_width = 3.0; ///< narrow band half-width in voxels

  StopCriterion stop = StopCriterion::NonnegativeCurvature;
  double stop_time = 0.0;       ///< for StopCriterion::Time
  std::int64_t stop_steps = 0;  ///< for StopCriterion::Steps
  /// NonnegativeCurvature: kappa >= -curvature_tolerance / h counts as nonnegative.
  double curvature_tolerance = 0.01;
  /// StarShaped: centre c; default: centroid of the tracked positions at each check.
  std::optional<Vec3> star_center;
  /// Step limit of the "until" criteria: the run stops there with stop_reached = false and
  /// stop_reason "max-steps" (the result holds the last state; no exception).
  std::int64_t max_steps = 20000;
  /// NonnegativeCurvature under topology preservation: stop with stop_reason
  /// "topology-pinned" when neither the minimum curvature (by more than 1e-3 / h) nor the
  /// number of surfels below the tolerance improved for at least `stall_steps` steps and for
  /// at least as many steps as the run took to its best state, and the most negative surfel
  /// lies within `pin_distance` voxels of a node whose sign change the topology constraint
  /// refused in that time (a neck, hole or thin part the constraint holds). Such a hold may
  /// still be transient (docs/evolve.md); 0 = off.
  std::int64_t stall_steps = 1000;
  double pin_distance = 3.0;
  /// Check the until-criterion every N steps (>= 1).
  int check_every = 1;
  /// Progress (percent of time/steps, unknown for until-criteria) and cancellation.
  Interrupter* interrupter = nullptr;

  /// EvolutionOptions with b = 1 (speed -kappa), Accuracy::High, topology preserved.
  [[nodiscard]] static EvolutionOptions default_evolution_options();
};

/// Figures of one run (also written to the CLI's STATS.json).
struct EvolveStats {
  std::int64_t steps = 0;
  double time = 0.0;
  double dt_last = 0.0;
  GridGeometry grid;
  std::string spacing_source;     ///< to_string(SpacingSource)
  double active_voxels_mean = 0.0; ///< mean over steps of the narrow-band node count
  double seconds_sdf = 0.0;       ///< bounds + SurfelSdf + LevelSet::from_source
  double seconds_evolve = 0.0;    ///< evolution + tracking + stop checks
  double ns_per_voxel_step = 0.0; ///< seconds_evolve / sum over steps of active voxels
  double cpu_seconds_evolve = 0.0; ///< CPU time of the process (all threads) during the evolution
  std::size_t surfels_in = 0;
  std::size_t surfels_out = 0;
  double peak_rss_mb = 0.0;       ///< peak resident set size of the process
  bool stop_reached = false;      ///< the stop criterion holds at the end
  /// Why the run ended: "criterion" (the stop criterion holds), "topology-pinned" (see
  /// EvolveOptions::stall_steps) or "max-steps".
  std::string stop_reason;
  std::size_t negative_surfels = 0; ///< NonnegativeCurvature: tracked surfels below -tolerance / h at the end
  double min_curvature = 0.0;     ///< min over tracked surfels at the end
  double star_fraction = 0.0;     ///< fraction of tracked surfels with n.(x - c) > 0
  double max_residual = 0.0;      ///< max |phi| at the tracked surfels, in voxels
  std::size_t unconverged = 0;    ///< surfels whose last projection did not converge
  std::size_t coincident_pairs = 0; ///< pairs of tracked surfels closer than 1e-6 h at the end
  std::size_t separated_pairs = 0;  ///< close pairs the tracker pushed apart (all steps)
  std::size_t reseated_surfels = 0; ///< lost surfels the tracker put back on the surface (all steps)
  std::size_t repaired_normals = 0; ///< input normals flipped by SurfelSdf
  std::int64_t topology_rejections = 0;
  std::int64_t reinitializations = 0;
};

/// Result of evolve_surfels(): #S tracked positions, unit normals, mean curvatures
/// (in the order of the input), the tracker records, the final level set, stats.
struct EvolveResult {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<double> curvatures;
  std::vector<TrackedSurfel> surfels;
  std::optional<LevelSet> level_set; ///< always set on return
  GridBounds bounds;
  EvolveStats stats;
};

/// Runs the first evolution on oriented surfels.
/// @param positions #S surfel centres; @param normals #S outward normals; @param radii #S radii
/// @throw levelset::Error (Usage) on bad input or options
/// @throw levelset::Cancelled if the interrupter asks to stop
[[nodiscard]] EvolveResult evolve_surfels(std::span<const Vec3> positions, std::span<const Vec3> normals,
                                          std::span<const double> radii, const EvolveOptions& options = {});

/// Continues an evolution from a level set and tracker records (e.g. loaded from an
/// EvolvedState) until `options`' stop criterion; `steps_done` / `time_done` are the
/// counters of the earlier run (Time / Steps criteria count from them).
[[nodiscard]] EvolveResult continue_evolution(LevelSet level_set, std::vector<TrackedSurfel> surfels,
                                              std::int64_t steps_done, double time_done,
                                              const EvolveOptions& options = {});

/// Evaluates the stop quantities of tracked surfels on `field`: the minimum mean
/// curvature and the fraction with n . (x - c) > 0.
struct SurfaceCheck {
  double min_curvature = 0.0;
  double star_fraction = 0.0;
  double max_residual = 0.0; ///< max |phi| / h
  std::size_t min_index = 0;       ///< the surfel of min_curvature (the first of equals)
  std::size_t below_threshold = 0; ///< surfels with curvature < curvature_threshold
};
/// `order`: the surfels in the order to visit them (SurfelTracker::spatial_order(), for
/// cache locality; empty = index order); the results do not depend on it.
[[nodiscard]] SurfaceCheck check_surface(const FieldSampler& field, const std::vector<TrackedSurfel>& surfels,
                                         const std::optional<Vec3>& star_center = std::nullopt,
                                         double curvature_threshold = -std::numeric_limits<double>::infinity(),
                                         std::span<const std::uint32_t> order = {});

/// Peak resident set size of this process in MiB (0 if unknown).
[[nodiscard]] double peak_rss_mb();

} // namespace levelset::numerics
