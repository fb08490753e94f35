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
/// 2. *Fold test* (`find_folds`): the fans are local and disagree where the sampling is
///    ambiguous, so only their *consensus triangles* are tested, those that at least two of
///    their three surfels' fans close: a surfel is folded when one of its consensus triangles
///    (a, b, c) is not positively oriented on the sphere (det[d_a, d_b, d_c] <= 0). (Testing
///    every fan triangle flagged ambiguous ones that no map can orient, and the repair, whose
///    rounds are judged by this count, then refused real improvements: triceratops 247 flipped
///    mesh triangles with that test, 118 with this one.)
/// 3. *Relaxation* (`repair_foldovers`): the folded surfels and a dilated neighbourhood are
///    moved, Gauss–Seidel, to the normalised weighted centroid of their ring on the sphere, the
///    surfels around the region staying fixed: a spherical Tutte embedding of the region
///    with a fixed boundary (Tutte 1963; Gotsman, Gu, Sheffer 2003 "Fundamentals of
///    spherical parameterization for 3D meshes"; Saba, Yavneh, Gotsman, Sheffer 2005
///    "Practical spherical embedding of manifold triangle meshes"). Regions still folded
///    after a round grow by more rings; the rounds, sweeps and seconds are bounded, and the
///    state with the fewest folded surfels is kept (the input if no round improved it).
/// 4. *Global stage*, when folds remain (whole limbs folded onto the body): every surfel is
///    relaxed, and the collapse of the iteration to a point is prevented by re-centring the
///    directions after each sweep (Gu, Wang, Chan, Thompson, Yau 2004), over-relaxed. It
///    trades area distortion for fewer folds (bunny on a 64-cell grid, never star-shaped
///    there: 6068 -> 1576 flipped mesh triangles, mean angle distortion 19.5 -> 7.1 degrees,
///    mean area distortion 6.1e3 -> 3.2e5) and is kept only where it lowers the fold count.
///
/// Positions and normals are the model's (the surface being parameterized), directions the
/// unit sphere directions of the same surfels.

#include "levelset/numerics/grid_geometry.h"
#include "levelset/base/interrupter.h"

#include <array>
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

  /// Consensus triangles: fan triangles that at least two of their three surfels' fans close
  /// (counter-clockwise seen from outside). The fans are local and disagree where the
  /// sampling is ambiguous (about 8 % of fan triangles are in no neighbour's fan); the
  /// consensus set is what a surface triangulation of the surfels would contain.
  std::vector<std::array<std::uint32_t, 3>> consensus;

  [[nodiscard]] std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  [[nodiscard]] std::size_t ring_size(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
};

/// Builds the fans from the surface. @param neighbours k (>= 4) nearest neighbours considered;
/// @param max_neighbours if larger, k doubles up to it for a surfel whose Voronoi cell the k
/// nearest do not pin down yet (they do not reach twice the cell's radius).
/// @throw std::invalid_argument on mismatched sizes
[[nodiscard]] SurfaceFans build_surface_fans(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                             int neighbours = 16, Interrupter* interrupter = nullptr,
                                             int max_neighbours = 0);

/// 1 for every folded surfel (see the file comment), also for surfels without a valid
/// (finite, unit) direction. @throw std::invalid_argument on mismatched sizes
[[nodiscard]] std::vector<std::uint8_t> find_folds(const SurfaceFans& fans, const std::vector<Vec3>& directions);

struct RepairOptions {
  int neighbours = 16;           ///< k of the surface fans
  int max_neighbours = 64;       ///< k grows up to this where the sampling is anisotropic (build_surface_fans)
  int dilation = 3;              ///< rings around the folded surfels relaxed with them (first round)
  int growth = 2;                ///< further rings per round while folds remain
  int max_rounds = 40;           ///< detect + relax rounds
  int sweeps_per_round = 200;    ///< Gauss–Seidel sweeps per round (fewer once converged)
  double tolerance = 1e-10;      ///< a sweep whose largest move (radians) is below this ends the round
  int patience = 4;              ///< stop after this many rounds without fewer folded surfels
  double max_seconds = 20.0;     ///< wall-clock bound of the whole repair
  /// Sweeps of the global stage (all surfels, re-centred) run when the local rounds leave
  /// folds; 0 = no global stage.
  int global_sweeps = 20000;
  int global_check_every = 25;   ///< global sweeps between two fold counts
  /// Successive over-relaxation factor of the global sweeps: bunny 5308 flipped mesh triangles
  /// at 1.0 (stalled), 2992 at 1.3, 1576 at 1.5 within the time bound; 1.9 diverges.
  double global_over_relaxation = 1.5;
  int global_patience = 80;      ///< stop the global stage after this many counts without gain
};

/// The fans with `options`' k and its growth bound (the ones the repair and the graph
/// embeddings use).
[[nodiscard]] SurfaceFans build_surface_fans(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                             const RepairOptions& options, Interrupter* interrupter = nullptr);

struct RepairStats {
  std::size_t folded_before = 0; ///< folded surfels found first
  std::size_t folded_after = 0;  ///< folded surfels left (0 = success)
  std::size_t moved = 0;         ///< surfels whose direction the repair changed
  int rounds = 0;
  std::int64_t sweeps = 0;
  std::int64_t global_sweeps = 0; ///< of them, sweeps of the global stage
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
