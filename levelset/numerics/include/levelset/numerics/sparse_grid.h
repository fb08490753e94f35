#pragma once
/// @file sparse_grid.h
/// @brief Block-sparse storage for narrow-band fields: 8^3-node blocks allocated only
/// near the surface, located through a dense coarse index table (one int32 per block
/// position, so a 1024^3 domain costs an 8 MiB table plus the band's blocks).
///
/// Layout: block b's 512 values are contiguous at `values()[b * kBlockVoxels]`, x fastest,
/// then y, then z. A table entry is the block's slot (>= 0) or, for an unallocated block,
/// `kOutside` / `kInside`: the block then reads as +background / -background.
/// Nodes outside the block range (beyond the domain) read as +background.
/// Every allocated block also has its 27 neighbour entries (slots or background codes)
/// precomputed, so stencil gathers never touch the table.

#include "levelset/numerics/grid_geometry.h"
#include "levelset/base/error.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace levelset::numerics {

inline constexpr int kBlockLog2 = 3;                                  ///< log2 of the block edge
inline constexpr int kBlockSize = 1 << kBlockLog2;                    ///< nodes per block edge (8)
inline constexpr int kBlockVoxels = kBlockSize * kBlockSize * kBlockSize; ///< nodes per block (512)

/// Index of neighbour (dx, dy, dz) in {-1, 0, 1}^3 within a 27-entry neighbour table.
constexpr int neighbor_index(int dx, int dy, int dz) { return (dz + 1) * 9 + (dy + 1) * 3 + (dx + 1); }

/// Linear index of the local node (x, y, z) in [0, 8)^3 inside a block.
constexpr int local_index(int x, int y, int z) { return (z * kBlockSize + y) * kBlockSize + x; }

template <typename Real>
class SparseGrid {
  static_assert(std::is_floating_point_v<Real>, "SparseGrid values must be float or double");

public:
  static constexpr std::int32_t kOutside = -1; ///< unallocated block, reads +background
  static constexpr std::int32_t kInside = -2;  ///< unallocated block, reads -background
  using Neighbors = std::array<std::int32_t, 27>;

  SparseGrid() = default;
  /// An empty grid (every block unallocated and outside) over `geometry`.
  /// @param background positive magnitude returned by unallocated blocks.
  SparseGrid(const GridGeometry& geometry, Real background) : geometry_(geometry), background_(background) {
    if (geometry.dims.x <= 0 || geometry.dims.y <= 0 || geometry.dims.z <= 0)
      throw usage_error("SparseGrid: grid dimensions must be positive");
    if (!(geometry.spacing > 0.0)) throw usage_error("SparseGrid: spacing must be positive");
    if (!(background > Real(0))) throw usage_error("SparseGrid: background must be positive");
    block_dims_ = (geometry.dims + Index3(kBlockSize - 1)) / kBlockSize;
    table_.assign(std::size_t(block_dims_.x) * block_dims_.y * block_dims_.z, kOutside);
  }

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] Real background() const { return background_; }
  /// Number of block positions along each axis (ceil(dims / 8)).
  [[nodiscard]] Index3 block_dims() const { return block_dims_; }
  [[nodiscard]] std::int64_t block_count() const { return std::int64_t(coords_.size()); }
  /// Block coordinate (in block units) of slot b.
  [[nodiscard]] const Index3& block_coord(std::int64_t b) const { return coords_[std::size_t(b)]; }
  /// Node index of local node (0,0,0) of slot b.
  [[nodiscard]] Index3 block_origin(std::int64_t b) const { return coords_[std::size_t(b)] * kBlockSize; }
  [[nodiscard]] const Neighbors& neighbors(std::int64_t b) const { return neighbors_[std::size_t(b)]; }

  [[nodiscard]] bool block_in_range(const Index3& bc) const {
    return bc.x >= 0 && bc.y >= 0 && bc.z >= 0 && bc.x < block_dims_.x && bc.y < block_dims_.y &&
           bc.z < block_dims_.z;
  }
  [[nodiscard]] std::size_t table_index(const Index3& bc) const {
    return (std::size_t(bc.z) * block_dims_.y + bc.y) * block_dims_.x + bc.x;
  }
  /// Table entry of block coordinate bc: a slot, kOutside or kInside (kOutside beyond the range).
  [[nodiscard]] std::int32_t entry(const Index3& bc) const {
    return block_in_range(bc) ? table_[table_index(bc)] : kOutside;
  }
  /// Sets the background sign of an unallocated block position.
  void set_background_entry(const Index3& bc, bool inside) {
    std::int32_t& e = table_[table_index(bc)];
    if (e >= 0) throw internal_error("SparseGrid: block is allocated");
    e = inside ? kInside : kOutside;
  }
  /// Value an unallocated entry reads as.
  [[nodiscard]] Real background_of(std::int32_t entry) const { return entry == kInside ? -background_ : background_; }

  [[nodiscard]] std::vector<Real>& values() { return values_; }
  [[nodiscard]] const std::vector<Real>& values() const { return values_; }
  [[nodiscard]] Real* block_values(std::int64_t b) { return values_.data() + b * kBlockVoxels; }
  [[nodiscard]] const Real* block_values(std::int64_t b) const { return values_.data() + b * kBlockVoxels; }

  /// Value of node ijk in `data` (an array laid out like values()); any ijk is allowed.
  [[nodiscard]] Real value(const Real* data, const Index3& ijk) const {
    if (ijk.x < 0 || ijk.y < 0 || ijk.z < 0) return background_;
    const Index3 bc(ijk.x >> kBlockLog2, ijk.y >> kBlockLog2, ijk.z >> kBlockLog2);
    if (bc.x >= block_dims_.x || bc.y >= block_dims_.y || bc.z >= block_dims_.z) return background_;
    const std::int32_t e = table_[table_index(bc)];
    if (e < 0) return background_of(e);
    const int m = kBlockSize - 1;
    return data[std::int64_t(e) * kBlockVoxels + local_index(ijk.x & m, ijk.y & m, ijk.z & m)];
  }
  [[nodiscard]] Real value(const Index3& ijk) const { return value(values_.data(), ijk); }
  /// Position of node ijk in an array laid out like values(), or -1 if its block is
  /// unallocated or beyond the grid.
  [[nodiscard]] std::int64_t node_offset(const Index3& ijk) const {
    if (ijk.x < 0 || ijk.y < 0 || ijk.z < 0) return -1;
    const Index3 bc(ijk.x >> kBlockLog2, ijk.y >> kBlockLog2, ijk.z >> kBlockLog2);
    if (bc.x >= block_dims_.x || bc.y >= block_dims_.y || bc.z >= block_dims_.z) return -1;
    const std::int32_t e = table_[table_index(bc)];
    if (e < 0) return -1;
    const int m = kBlockSize - 1;
    return std::int64_t(e) * kBlockVoxels + local_index(ijk.x & m, ijk.y & m, ijk.z & m);
  }

  /// Allocates block bc (must be in range and unallocated), filled with `fill`; returns its slot.
  /// Neighbour tables are stale until update_neighbors().
  std::int64_t add_block(const Index3& bc, Real fill) {
    if (!block_in_range(bc)) throw internal_error("SparseGrid: block coordinate out of range");
    std::int32_t& e = table_[table_index(bc)];
    if (e >= 0) throw internal_error("SparseGrid: block already allocated");
    e = std::int32_t(coords_.size());
    coords_.push_back(bc);
    values_.resize(values_.size() + kBlockVoxels, fill);
    return e;
  }

  /// Removes every slot b with keep[b] == 0; a removed block's position reads as
  /// -background if inside[b] != 0, else +background. The kept blocks beyond the new block
  /// count move into the freed slots below it, in increasing order of both (deterministic;
  /// only as many blocks are copied as were removed); neighbour tables are rebuilt.
  void remove_blocks(const std::vector<char>& keep, const std::vector<char>& inside) {
    const std::int64_t n = block_count();
    std::int64_t kept = 0;
    for (std::int64_t b = 0; b < n; ++b) {
      if (keep[std::size_t(b)]) {
        ++kept;
        continue;
      }
      table_[table_index(coords_[std::size_t(b)])] = inside[std::size_t(b)] ? kInside : kOutside;
    }
    std::int64_t hole = 0;
    for (std::int64_t b = kept; b < n; ++b) {
      if (!keep[std::size_t(b)]) continue;
      while (keep[std::size_t(hole)]) ++hole; // a hole below `kept` for every kept block above it
      std::copy(block_values(b), block_values(b) + kBlockVoxels, block_values(hole));
      coords_[std::size_t(hole)] = coords_[std::size_t(b)];
      table_[table_index(coords_[std::size_t(hole)])] = std::int32_t(hole);
      ++hole;
    }
    coords_.resize(std::size_t(kept));
    values_.resize(std::size_t(kept) * kBlockVoxels);
    update_neighbors();
  }

  /// Recomputes the 27-entry neighbour table of every block.
  void update_neighbors() {
    neighbors_.resize(coords_.size());
    for (std::size_t b = 0; b < coords_.size(); ++b) {
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            neighbors_[b][std::size_t(neighbor_index(dx, dy, dz))] = entry(coords_[b] + Index3(dx, dy, dz));
    }
  }

  /// Raw access to the coarse table (for serialisation and flood fill).
  [[nodiscard]] const std::vector<std::int32_t>& table() const { return table_; }
  [[nodiscard]] std::vector<std::int32_t>& table() { return table_; }

private:
  GridGeometry geometry_{};
  Real background_ = Real(1);
  Index3 block_dims_{0};
  std::vector<std::int32_t> table_;
  std::vector<Index3> coords_;
  std::vector<Neighbors> neighbors_;
  std::vector<Real> values_;
};

} // namespace levelset::numerics
