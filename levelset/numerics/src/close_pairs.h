#pragma once
/// @file close_pairs.h
/// @brief The surfel tracker's neighbour structure for the pair separation: points sorted
/// by the grid cell they lie in, kept sorted from step to step (a surfel changes its cell
/// only now and then), and the pairs closer than a tolerance found cell by cell in parallel.
/// Replaces a KD-tree built serially per step and sweep. Internal to the tracker.

#include "levelset/numerics/grid_geometry.h"
#include "levelset/numerics/surfel_tracker.h"

#include <cstdint>
#include <span>
#include <vector>

namespace levelset::numerics::detail {

class CellSortedPoints {
public:
  /// Sorts the points by the cell of `geometry` they lie in (index order within a cell).
  /// After the first call only the points whose cell changed are re-sorted and merged back.
  /// `changed`: indices of the points that may have moved since the last call (null: all).
  void update(std::span<const Vec3> points, const GridGeometry& geometry,
              const std::vector<std::size_t>* changed = nullptr);

  /// Every pair (i < j) with |p_i - p_j| < tolerance (tolerance < the grid spacing), sorted
  /// by (first, second). `involving`: only pairs with at least one point marked there (the
  /// others are known to be apart). Points must be those of the last update().
  void pairs_closer_than(std::span<const Vec3> points, double tolerance, std::vector<CoincidentPair>& out,
                         const std::vector<char>* involving = nullptr) const;

  /// The points sorted by cell, block by block of the grid (cache-friendly loop order).
  [[nodiscard]] const std::vector<std::uint32_t>& order() const { return order_; }

private:
  [[nodiscard]] std::uint64_t key_of(const Vec3& p) const;
  /// First position in order_ of the cell `key` (order_.size() if absent).
  [[nodiscard]] std::size_t find_cell(std::uint64_t key) const;

  GridGeometry geometry_;
  std::vector<std::uint64_t> keys_;        ///< per point: its cell's key
  std::vector<std::uint32_t> order_;       ///< points sorted by (key, index)
  std::vector<std::uint64_t> sorted_keys_; ///< keys_[order_[k]]
  std::vector<std::size_t> cells_;         ///< start of each cell's run in order_, then order_.size()
};

} // namespace levelset::numerics::detail
