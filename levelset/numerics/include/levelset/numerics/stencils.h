#pragma once
/// @file stencils.h
/// @brief Gathering neighbourhoods from the block-sparse grid.
///
/// The evolution works block by block on a padded tile: the block's 8^3 nodes plus a
/// halo of kHalo nodes on each side copied from the 26 neighbour blocks (or the
/// background value where a neighbour is unallocated). The kernels then read any
/// neighbour with a constant offset, without table look-ups or branches, which keeps
/// the inner loops contiguous and vectorisable.

#include "levelset/numerics/sparse_grid.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>

namespace levelset::numerics {

inline constexpr int kHalo = 3;                                 ///< halo width (WENO5 needs 3)
inline constexpr int kTileSize = kBlockSize + 2 * kHalo;        ///< tile edge (14)
inline constexpr int kTileVoxels = kTileSize * kTileSize * kTileSize;
inline constexpr std::ptrdiff_t kTileStrideY = kTileSize;       ///< offset of +y in a tile
inline constexpr std::ptrdiff_t kTileStrideZ = kTileSize * kTileSize; ///< offset of +z in a tile

/// Tile index of block-local node (x, y, z); x, y, z may be in [-kHalo, 8 + kHalo).
constexpr std::ptrdiff_t tile_index(int x, int y, int z) {
  return (std::ptrdiff_t(z + kHalo) * kTileSize + (y + kHalo)) * kTileSize + (x + kHalo);
}

/// Copies block b of `data` (laid out like grid.values()) and its halo into `tile`
/// (kTileVoxels values, indexed with tile_index()). With Halo < kHalo only the inner
/// (8 + 2 Halo)^3 nodes of the tile are written (kernels with narrower stencils copy less).
template <int Halo = kHalo, typename Real>
void gather_tile(const SparseGrid<Real>& grid, const Real* data, std::int64_t b, Real* tile) {
  static_assert(Halo >= 1 && Halo <= kHalo, "gather_tile: halo out of range");
  const auto& nb = grid.neighbors(b);
  constexpr int m = kBlockSize - 1;
  // Row by row: each tile row along x is three runs of constant length (the halo from the
  // previous block, the block's own row, the halo from the next block), so every copy has a
  // compile-time length; an unallocated neighbour contributes its background value.
  const auto run = [&](std::int32_t e, int src_x, int ly, int lz, Real* dst, auto length) {
    constexpr int n = decltype(length)::value;
    if (e < 0) {
      const Real v = grid.background_of(e);
      for (int x = 0; x < n; ++x) dst[x] = v;
      return;
    }
    const Real* src = data + std::int64_t(e) * kBlockVoxels + local_index(src_x, ly, lz);
    for (int x = 0; x < n; ++x) dst[x] = src[x];
  };
  for (int z = -Halo; z < kBlockSize + Halo; ++z) {
    const int dz = z < 0 ? -1 : (z > m ? 1 : 0);
    for (int y = -Halo; y < kBlockSize + Halo; ++y) {
      const int dy = y < 0 ? -1 : (y > m ? 1 : 0);
      Real* dst = tile + tile_index(-Halo, y, z);
      run(nb[std::size_t(neighbor_index(-1, dy, dz))], kBlockSize - Halo, y & m, z & m, dst,
          std::integral_constant<int, Halo>{});
      run(nb[std::size_t(neighbor_index(0, dy, dz))], 0, y & m, z & m, dst + Halo,
          std::integral_constant<int, kBlockSize>{});
      run(nb[std::size_t(neighbor_index(1, dy, dz))], 0, y & m, z & m, dst + Halo + kBlockSize,
          std::integral_constant<int, Halo>{});
    }
  }
}

/// Whether every node of the tile row starting at `row` (block-local x = 0..7) is far field:
/// the row, the nodes beyond its ends and its four neighbour rows (+-y, +-z) are all clamped
/// to +-bg, so no first or second central difference of the row sees the band.
template <typename Real>
bool row_is_far_field(const Real* row, Real bg) {
  int clamped = 0;
  for (int x = 0; x < kBlockSize; ++x) {
    const Real nearest =
        std::min(std::min(std::abs(row[x]), std::min(std::abs(row[x + kTileStrideY]), std::abs(row[x - kTileStrideY]))),
                 std::min(std::abs(row[x + kTileStrideZ]), std::abs(row[x - kTileStrideZ])));
    clamped += nearest >= bg ? 1 : 0;
  }
  return clamped == kBlockSize && std::abs(row[-1]) >= bg && std::abs(row[kBlockSize]) >= bg;
}

/// The 3x3x3 neighbourhood of node ijk, read through the grid's table (for point queries,
/// not for loops over the band). Entry neighbor_index(dx, dy, dz) holds phi(ijk + (dx,dy,dz)).
template <typename Real>
void gather_box(const SparseGrid<Real>& grid, const Real* data, const Index3& ijk, Real* box27) {
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        box27[neighbor_index(dx, dy, dz)] = grid.value(data, ijk + Index3(dx, dy, dz));
}

} // namespace levelset::numerics
