#pragma once
/// @file repair.h
/// @brief Fold-over repair of a spherical parameterization, from the surfels alone (no mesh).
///
/// 1. *Surface fans* (`build_surface_fans`): every surfel's natural neighbours on the ORIGINAL
///    surface: its k nearest neighbours are projected on the tangent plane of the
///    neighbourhood (mean normal) and the surfel's Voronoi cell among them is cut out of the
///    plane; the neighbours whose bisectors bound the cell are its Delaunay 1-ring, in
///    counter-clockwise order seen from outside. Consecutive ring members span the fan's
///    triangles (a local Delaunay triangulation, as in surfel "umbrella" reconstruction).
/// 2. *Fold test* (`find_folds`): surfel i is folded when one of its fan triangles
///    (d_i, d_a, d_b) is not positively oriented on the sphere (det[d_i, d_a, d_b] <= 0) or
///    the ring does not wind exactly once around d_i (across an open side of the fan, where
///    the k nearest neighbours leave a gap, the ring turns counter-clockwise as on the surface).
/// 3. *Relaxation* (`repair_foldovers`): the folded surfels and a dilated neighbourhood are
///    moved, Gauss–Seidel, to the normalised weighted centroid of their ring on the sphere, the
///    surfels around the region staying fixed: a spherical Tutte embedding of the region
///    with a fixed boundary (Tutte 1963; Gotsman, Gu, Sheffer 2003 "Fundamentals of
///    spherical parameterization for 3D meshes"; Saba, Yavneh, Gotsman, Sheffer 2005
///    "Practical spherical embedding of manifold triangle meshes"). Regions still folded
///    after a round grow by more rings; the rounds, sweeps and seconds are bounded, and the
///    state with the fewest folded surfels is kept (the input if no round improved it).
///
/// Positions and normals are the model's (the surface being parameterized), directions the
/// unit sphere directions of the same surfels.

#include "levelset/grid_geometry.h"
#include "levelset/interrupter.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace levelset::mapping {

/// Every surfel's natural-neighbour ring on the surface (CSR layout).
struct SurfaceFans {
  std::vector<std::uint32_t> offsets; ///< #S + 1; ring of i = members[offsets[i] .. offsets[i+1])
  std::vector<std::uint32_t> members; ///< neighbour indices, counter-clockwise seen from outside
  /// Per member k of ring i: 1 if (members[k], members[k+1 cyclic]) closes a fan triangle with
  /// i (0 where the surfel's k nearest neighbours leave an open side).
  std::vector<std::uint8_t> closed;
  /// Per member: its positive relaxation weight (sum 1 over a ring): Floater's mean value
  /// weights in the tangent plane for a closed ring (they reproduce a planar fan exactly, so
  /// the relaxation keeps the surface's shape where it can), 1/|x_j - x_i| otherwise.
  std::vector<double> weights;

  [[nodiscard]] std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  [[nodiscard]] std::size_t ring_size(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
};

/// Builds the fans from the surface. @param neighbours k (>= 4) nearest neighbours considered.
/// @throw std::invalid_argument on mismatched sizes
[[nodiscard]] SurfaceFans build_surface_fans(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                             int neighbours = 16, Interrupter* interrupter = nullptr);

/// 1 for every folded surfel (see the file comment), also for surfels without a valid
/// (finite, unit) direction. @throw std::invalid_argument on mismatched sizes
[[nodiscard]] std::vector<std::uint8_t> find_folds(const SurfaceFans& fans, const std::vector<Vec3>& directions);

struct RepairOptions {
  int neighbours = 16;           ///< k of the surface fans
  int dilation = 3;              ///< rings around the folded surfels relaxed with them (first round)
  int growth = 2;                ///< further rings per round while folds remain
  int max_rounds = 40;           ///< detect + relax rounds
  int sweeps_per_round = 200;    ///< Gauss–Seidel sweeps per round (fewer once converged)
  double tolerance = 1e-10;      ///< a sweep whose largest move (radians) is below this ends the round
  int patience = 4;              ///< stop after this many rounds without fewer folded surfels
  double max_seconds = 20.0;     ///< wall-clock bound of the whole repair
};

struct RepairStats {
  std::size_t folded_before = 0; ///< folded surfels found first
  std::size_t folded_after = 0;  ///< folded surfels left (0 = success)
  std::size_t moved = 0;         ///< surfels whose direction the repair changed
  int rounds = 0;
  std::int64_t sweeps = 0;
  double seconds = 0.0;
  bool time_limit_hit = false;
};

/// Repairs fold-overs in place. Surfels that are not folded and not near a fold keep their
/// direction bit for bit. @throw std::invalid_argument on mismatched sizes,
/// levelset::Cancelled on cancellation
RepairStats repair_foldovers(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                             std::vector<Vec3>& directions, const RepairOptions& options = {},
                             Interrupter* interrupter = nullptr);

/// The same with fans built already (e.g. reused across calls).
RepairStats repair_foldovers(const SurfaceFans& fans, std::vector<Vec3>& directions,
                             const RepairOptions& options = {}, Interrupter* interrupter = nullptr);

} // namespace levelset::mapping
