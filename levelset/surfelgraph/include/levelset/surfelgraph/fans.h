#pragma once
/// @file fans.h
/// @brief Every surfel's natural-neighbour fan on the surface, from positions and normals
/// alone: the local triangulation the fold test, the repair and the graph embeddings share.
///
/// A surfel's k nearest neighbours (those on its sheet of the surface: not facing the other
/// way, not in front of or behind it) are projected on the tangent plane of the
/// neighbourhood (mean normal) and the surfel's Voronoi cell among them is cut out of the
/// plane; the neighbours whose bisectors bound the cell are its Delaunay 1-ring, in
/// counter-clockwise order seen from outside. Consecutive ring members span the fan's
/// triangles (a local Delaunay triangulation, as in surfel "umbrella" reconstruction).

#include "levelset/base/interrupter.h"
#include "levelset/base/vec.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace levelset::surfelgraph {

/// Every surfel's natural-neighbour ring on the surface (CSR layout).
struct SurfaceFans {
  std::vector<std::uint32_t> offsets; ///< #S + 1; ring of i = members[offsets[i] .. offsets[i+1])
  std::vector<std::uint32_t> members; ///< neighbour indices, counter-clockwise seen from outside
  /// Per member k of ring i: 1 if (members[k], members[k+1 cyclic]) closes a fan triangle with
  /// i (0 where the surfel's k nearest neighbours leave an open side).
  std::vector<std::uint8_t> closed;
  /// Per member: its positive relaxation weight (sum 1 over a ring): Floater's mean value
  /// weights in the tangent plane for a closed ring (they reproduce a planar fan exactly, so
  /// a relaxation keeps the surface's shape where it can), 1/|x_j - x_i| otherwise.
  std::vector<double> weights;

  /// Consensus triangles: fan triangles that at least two of their three surfels' fans close
  /// (counter-clockwise seen from outside). The fans are local and disagree where the
  /// sampling is ambiguous; the consensus set is what a surface triangulation of the surfels
  /// would contain.
  std::vector<std::array<std::uint32_t, 3>> consensus;

  [[nodiscard]] std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  [[nodiscard]] std::size_t ring_size(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
};

struct FanOptions {
  int neighbours = 16;     ///< k (>= 4) nearest neighbours considered first
  /// k doubles up to this for a surfel whose Voronoi cell its k nearest do not pin down yet
  /// (they do not reach twice the cell's radius: anisotropic sampling, such as a pole surfel
  /// far from a dense ring around it).
  int max_neighbours = 64;
};

/// Builds the fans. @throw Error (BadInput) on mismatched sizes, Cancelled
[[nodiscard]] SurfaceFans build_surface_fans(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                             const FanOptions& options = {}, Interrupter* interrupter = nullptr);

} // namespace levelset::surfelgraph
