#pragma once
/// @file grid_bounds.h
/// @brief Choosing the computational grid for a surfel model: spacing and extent.
///
/// The domain holds the model's bounding box and, because the evolved surface is later
/// expanded to its bounding sphere, also the bounding sphere about the centroid grown by
/// the motion's reach (`reach`: how far the surface may move outward), plus
/// `margin_voxels` nodes on every side. The spacing is, in order of precedence: the
/// user's voxel size; the user's resolution along the longest bounding-box axis; or the
/// method's heuristic `spacing_factor x` a robust small surfel radius (the
/// `radius_percentile` quantile of the radii, so one tiny surfel cannot blow up the grid).
/// Heuristic spacings are then coarsened to at most `max_cells` cells along the domain's
/// longest axis and until the grid fits `max_nodes`.

#include "levelset/numerics/grid_geometry.h"

#include <cstdint>
#include <span>
#include <string>

namespace levelset::numerics {

/// How the grid spacing was decided (for stats and messages).
enum class SpacingSource { VoxelSize, Resolution, SurfelRadius, MemoryBudget, StepBudget };

/// "voxel-size", "resolution", "surfel-radius", "memory-budget", "step-budget".
[[nodiscard]] std::string to_string(SpacingSource source);

/// Options for make_grid_bounds(). Defaults follow the method (0.7 x smallest radius).
struct GridBoundsOptions {
  /// If > 0: the spacing h (world units). Takes precedence over everything else.
  double voxel_size = 0.0;
  /// If > 0: number of cells along the longest axis of the bounding box (h = extent / N).
  int resolution = 0;
  /// Heuristic: h = spacing_factor x (radius_percentile quantile of the surfel radii).
  double spacing_factor = 0.7;
  /// Quantile in [0, 1] used instead of the minimum radius (0 would be the minimum).
  double radius_percentile = 0.05;
  /// Free nodes between the bounding sphere (and box), grown by `reach`, and the domain
  /// boundary: at least the band's half-width + 1, so that the band never reaches the boundary.
  int margin_voxels = 4;
  /// How far (world units) the surface may move outward beyond its bounding sphere during
  /// the evolution, the motion's reach (EvolveOptions: outward speed x time): the domain
  /// holds the bounding sphere grown by it. 0 for motions that do not grow the surface
  /// (mean curvature flow keeps it inside its bounding sphere).
  double reach = 0.0;
  /// Step budget: a heuristic spacing is coarsened so that the domain's longest axis has at
  /// most this many cells (0 = no cap). Explicit curvature flow needs a number of steps that
  /// grows as 1/h^2 (dt = h^2 / 12) at a cost per step that grows as 1/h^2 (the band), so the
  /// heuristic's 320^3–508^3 grids on the shared models took 10+ minutes (docs/evolve.md).
  int max_cells = 160;
  /// Memory budget: heuristic spacings are increased until dims.x*dims.y*dims.z <= max_nodes.
  /// Explicit voxel sizes / resolutions exceeding it throw instead.
  std::int64_t max_nodes = std::int64_t(512) * 512 * 512;
};

/// The chosen grid plus the model quantities it was derived from.
struct GridBounds {
  GridGeometry geometry;
  Vec3 box_min{0.0}, box_max{0.0}; ///< axis-aligned bounding box of the surfel centres
  Vec3 centroid{0.0};              ///< area-weighted (radius^2) centroid of the surfels
  double bounding_radius = 0.0;    ///< max |x_i - centroid| + max radius
  SpacingSource spacing_source = SpacingSource::SurfelRadius;
};

/// Chooses spacing and extent for a surfel model.
/// @param positions #N surfel centres; @param radii #N surfel radii (> 0), or empty when an
///        explicit voxel size or resolution is given.
/// @throw levelset::Error (Usage) on empty input, size mismatch, non-finite values,
///        non-positive options, or a grid that exceeds options.max_nodes.
[[nodiscard]] GridBounds make_grid_bounds(std::span<const Vec3> positions,
                                          std::span<const double> radii,
                                          const GridBoundsOptions& options = {});

/// Smallest domain of spacing h that contains [lo, hi] with `margin` nodes to spare on
/// every side; the node grid is aligned to integer multiples of h (origin = h * integer).
[[nodiscard]] GridGeometry grid_around(const Vec3& lo, const Vec3& hi, double h, int margin);

} // namespace levelset::numerics
