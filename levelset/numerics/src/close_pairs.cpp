#include "close_pairs.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "levelset/numerics/sparse_grid.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace levelset::numerics::detail {

namespace {

constexpr int kAxisBits = 21;                       ///< bits of a cell coordinate in a key
constexpr std::int64_t kAxisOffset = 1 << (kAxisBits - 1); ///< cells from -2^20 to 2^20 - 1

/// Runs of at most this many points are searched pair by pair, longer ones by a sweep along x.
constexpr std::size_t kPairwiseRun = 32;

Index3 cell_of(const GridGeometry& g, const Vec3& p) { return Index3(glm::floor(g.world_to_index(p))); }

/// Appends the pairs (i < j) of `run` closer than tolerance to `out`.
void pairs_in_run(std::span<const Vec3> points, std::span<const std::uint32_t> run, double tolerance,
                  const std::vector<char>* involving, std::vector<CoincidentPair>& out) {
  const double tol2 = tolerance * tolerance;
  const auto consider = [&](std::uint32_t a, std::uint32_t b) {
    if (involving != nullptr && !(*involving)[a] && !(*involving)[b]) return;
    const Vec3 d = points[b] - points[a];
    const double d2 = glm::dot(d, d);
    if (d2 < tol2) out.push_back({std::min(a, b), std::max(a, b), std::sqrt(d2)});
  };
  if (run.size() <= kPairwiseRun) {
    for (std::size_t i = 0; i < run.size(); ++i)
      for (std::size_t j = i + 1; j < run.size(); ++j) consider(run[i], run[j]);
    return;
  }
  std::vector<std::uint32_t> by_x(run.begin(), run.end());
  std::sort(by_x.begin(), by_x.end(), [&](std::uint32_t a, std::uint32_t b) {
    return points[a].x != points[b].x ? points[a].x < points[b].x : a < b;
  });
  for (std::size_t i = 0; i < by_x.size(); ++i)
    for (std::size_t j = i + 1; j < by_x.size() && points[by_x[j]].x - points[by_x[i]].x <= tolerance; ++j)
      consider(by_x[i], by_x[j]);
}

} // namespace

std::uint64_t CellSortedPoints::key_of(const Vec3& p) const {
  // Block-major: the block's coordinates (z, y, x), then the cell's within the block, so that
  // loops in this order read one block of the grid after the other.
  const Index3 c = cell_of(geometry_, p);
  std::uint64_t block = 0, local = 0;
  for (int a = 2; a >= 0; --a) {
    const std::int64_t v =
        std::clamp<std::int64_t>(std::int64_t(c[a]) + kAxisOffset, 0, (std::int64_t(1) << kAxisBits) - 1);
    block = (block << (kAxisBits - kBlockLog2)) | std::uint64_t(v >> kBlockLog2);
    local = (local << kBlockLog2) | std::uint64_t(v & (kBlockSize - 1));
  }
  return (block << (3 * kBlockLog2)) | local;
}

std::size_t CellSortedPoints::find_cell(std::uint64_t key) const {
  const auto it = std::lower_bound(sorted_keys_.begin(), sorted_keys_.end(), key);
  return it != sorted_keys_.end() && *it == key ? std::size_t(it - sorted_keys_.begin()) : order_.size();
}

void CellSortedPoints::update(std::span<const Vec3> points, const GridGeometry& geometry,
                              const std::vector<std::size_t>* changed) {
  if (points.size() >= (std::size_t(1) << 32)) throw std::length_error("close pairs: too many points");
  const bool rebuild = keys_.size() != points.size() || geometry.spacing != geometry_.spacing ||
                       geometry.origin != geometry_.origin;
  geometry_ = geometry;
  const auto n = std::int64_t(points.size());
  if (rebuild) {
    keys_.resize(points.size());
    parallel_for(0, n, 4096, [&](std::int64_t i) { keys_[std::size_t(i)] = key_of(points[std::size_t(i)]); });
    order_.resize(points.size());
    for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = std::uint32_t(i);
    std::sort(order_.begin(), order_.end(),
              [&](std::uint32_t a, std::uint32_t b) { return keys_[a] != keys_[b] ? keys_[a] < keys_[b] : a < b; });
  } else {
    // The points whose cell changed leave their place; the rest stay sorted.
    std::vector<char> moved(points.size(), 0);
    const auto recompute = [&](std::size_t i) {
      const std::uint64_t k = key_of(points[i]);
      if (k != keys_[i]) moved[i] = 1;
      keys_[i] = k;
    };
    if (changed != nullptr) {
      for (const std::size_t i : *changed) recompute(i);
    } else {
      parallel_for(0, n, 4096, [&](std::int64_t i) { recompute(std::size_t(i)); });
    }
    std::vector<std::uint32_t> stay, movers;
    stay.reserve(order_.size());
    for (const std::uint32_t i : order_) (moved[i] ? movers : stay).push_back(i);
    if (!movers.empty()) {
      const auto less = [&](std::uint32_t a, std::uint32_t b) {
        return keys_[a] != keys_[b] ? keys_[a] < keys_[b] : a < b;
      };
      std::sort(movers.begin(), movers.end(), less);
      std::merge(stay.begin(), stay.end(), movers.begin(), movers.end(), order_.begin(), less);
    }
  }
  sorted_keys_.resize(order_.size());
  parallel_for(0, n, 4096, [&](std::int64_t k) { sorted_keys_[std::size_t(k)] = keys_[order_[std::size_t(k)]]; });
  cells_.clear();
  for (std::size_t k = 0; k < sorted_keys_.size(); ++k)
    if (k == 0 || sorted_keys_[k] != sorted_keys_[k - 1]) cells_.push_back(k);
  cells_.push_back(order_.size());
}

void CellSortedPoints::pairs_closer_than(std::span<const Vec3> points, double tolerance,
                                         std::vector<CoincidentPair>& out, const std::vector<char>* involving) const {
  out.clear();
  if (!(tolerance < geometry_.spacing)) throw usage_error("close pairs: tolerance must be below the cell size");
  const std::int64_t ncells = std::int64_t(cells_.size()) - 1;
  if (ncells <= 0) return;
  // Cells in chunks, each chunk's pairs in its own list: concatenated in chunk order, the
  // result does not depend on the thread count.
  constexpr std::int64_t kChunk = 256;
  const std::int64_t nchunks = (ncells + kChunk - 1) / kChunk;
  std::vector<std::vector<CoincidentPair>> found(static_cast<std::size_t>(nchunks));
  const double edge = tolerance / geometry_.spacing;
  parallel_for(0, nchunks, 1, [&](std::int64_t chunk) {
    std::vector<CoincidentPair>& list = found[std::size_t(chunk)];
    const std::int64_t end = std::min(ncells, (chunk + 1) * kChunk);
    for (std::int64_t c = chunk * kChunk; c < end; ++c) {
      const std::span<const std::uint32_t> run(order_.data() + cells_[std::size_t(c)],
                                               cells_[std::size_t(c) + 1] - cells_[std::size_t(c)]);
      pairs_in_run(points, run, tolerance, involving, list);
      // A partner in another cell: both lie within the tolerance of the face (edge, corner)
      // between the cells, so each of the two looks there; the one with the smaller index
      // reports the pair.
      for (const std::uint32_t i : run) {
        const Vec3 q = geometry_.world_to_index(points[i]);
        const Vec3 f = q - glm::floor(q);
        int lo[3], hi[3];
        bool near = false;
        for (int a = 0; a < 3; ++a) {
          lo[a] = f[a] < edge ? -1 : 0;
          hi[a] = f[a] > 1.0 - edge ? 1 : 0;
          near = near || lo[a] != 0 || hi[a] != 0;
        }
        if (!near) continue;
        const Index3 ci = cell_of(geometry_, points[i]);
        for (int dz = lo[2]; dz <= hi[2]; ++dz)
          for (int dy = lo[1]; dy <= hi[1]; ++dy)
            for (int dx = lo[0]; dx <= hi[0]; ++dx) {
              if (dx == 0 && dy == 0 && dz == 0) continue;
              const Vec3 probe = geometry_.node_to_world(ci + Index3(dx, dy, dz)) + 0.5 * geometry_.spacing;
              const std::uint64_t key = key_of(probe);
              for (std::size_t k = find_cell(key); k < order_.size() && sorted_keys_[k] == key; ++k) {
                const std::uint32_t j = order_[k];
                if (j <= i) continue;
                if (involving != nullptr && !(*involving)[i] && !(*involving)[j]) continue;
                const Vec3 d = points[j] - points[i];
                const double d2 = glm::dot(d, d);
                if (d2 < tolerance * tolerance) list.push_back({i, j, std::sqrt(d2)});
              }
            }
      }
    }
  });
  for (const auto& list : found) out.insert(out.end(), list.begin(), list.end());
  std::sort(out.begin(), out.end(), [](const CoincidentPair& a, const CoincidentPair& b) {
    return a.first != b.first ? a.first < b.first : a.second < b.second;
  });
}

} // namespace levelset::numerics::detail
