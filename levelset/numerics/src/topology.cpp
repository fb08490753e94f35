#include "levelset/numerics/topology.h"

#include "levelset/base/parallel.h"

#include <glm/common.hpp>

#include <array>
#include <numeric>
#include <vector>

namespace levelset::numerics {

namespace {

struct Offsets {
  std::array<Index3, 27> d;
  // adjacency lists between the 27 positions
  std::array<std::vector<int>, 27> adj26, adj6;
  Offsets() {
    for (int i = 0; i < 27; ++i) d[std::size_t(i)] = Index3(i % 3 - 1, (i / 3) % 3 - 1, i / 9 - 1);
    for (int i = 0; i < 27; ++i)
      for (int j = 0; j < 27; ++j) {
        if (i == j || i == 13 || j == 13) continue;
        const Index3 e = glm::abs(d[std::size_t(i)] - d[std::size_t(j)]);
        if (e.x <= 1 && e.y <= 1 && e.z <= 1) adj26[std::size_t(i)].push_back(j);
        if (e.x + e.y + e.z == 1) adj6[std::size_t(i)].push_back(j);
      }
  }
};

const Offsets& offsets() {
  static const Offsets o;
  return o;
}

/// Components of the positions in `members` (bitmask, centre excluded) under `adj`; only
/// components containing a position of `must_touch` count (all positions if 0).
int count_local_components(std::uint32_t members, const std::array<std::vector<int>, 27>& adj,
                           std::uint32_t must_touch) {
  std::uint32_t seen = 0;
  int components = 0;
  int stack[27];
  for (int s = 0; s < 27; ++s) {
    if (!(members & (1u << s)) || (seen & (1u << s))) continue;
    int top = 0;
    stack[top++] = s;
    seen |= 1u << s;
    bool touches = must_touch == 0;
    while (top > 0) {
      const int i = stack[--top];
      if (must_touch & (1u << i)) touches = true;
      for (int j : adj[std::size_t(i)])
        if ((members & (1u << j)) && !(seen & (1u << j))) {
          seen |= 1u << j;
          stack[top++] = j;
        }
    }
    if (touches) ++components;
  }
  return components;
}

constexpr std::uint32_t kAll26 = ((1u << 27) - 1) & ~(1u << 13);

std::uint32_t mask18() {
  std::uint32_t m = 0;
  for (int i = 0; i < 27; ++i) {
    const Index3 e = glm::abs(offsets().d[std::size_t(i)]);
    if (i != 13 && e.x + e.y + e.z <= 2) m |= 1u << i;
  }
  return m;
}

std::uint32_t mask6() {
  std::uint32_t m = 0;
  for (int i = 0; i < 27; ++i) {
    const Index3 e = glm::abs(offsets().d[std::size_t(i)]);
    if (e.x + e.y + e.z == 1) m |= 1u << i;
  }
  return m;
}

} // namespace

int topological_number_foreground(Neighborhood27 n) {
  return count_local_components(n & kAll26, offsets().adj26, 0);
}

int topological_number_background(Neighborhood27 n) {
  static const std::uint32_t m18 = mask18(), m6 = mask6();
  return count_local_components(~n & m18, offsets().adj6, m6);
}

bool is_simple_point(Neighborhood27 n) {
  return topological_number_foreground(n) == 1 && topological_number_background(n) == 1;
}

template <typename Real>
std::int64_t preserve_topology(const SparseGrid<Real>& grid, const Real* old_values, Real* new_values, Real epsilon,
                               std::vector<Index3>* refused, const std::vector<std::int64_t>* blocks) {
  std::vector<std::int64_t> every;
  if (blocks == nullptr) {
    every.resize(std::size_t(grid.block_count()));
    std::iota(every.begin(), every.end(), std::int64_t(0));
    blocks = &every;
  }
  const std::int64_t nscan = std::int64_t(blocks->size());
  std::vector<std::vector<int>> candidates(static_cast<std::size_t>(nscan));
  parallel_for(0, nscan, 8, [&](std::int64_t j) {
    const std::int64_t b = (*blocks)[std::size_t(j)];
    const Real* o = old_values + b * kBlockVoxels;
    const Real* v = new_values + b * kBlockVoxels;
    for (int i = 0; i < kBlockVoxels; ++i)
      if ((o[i] < Real(0)) != (v[i] < Real(0))) candidates[std::size_t(j)].push_back(i);
  });
  // Put every candidate back to its old sign, then accept the flips one by one.
  std::vector<Real> wanted;
  for (std::int64_t j = 0; j < nscan; ++j) {
    const std::int64_t b = (*blocks)[std::size_t(j)];
    for (int i : candidates[std::size_t(j)]) {
      const std::int64_t k = b * kBlockVoxels + i;
      wanted.push_back(new_values[k]);
      new_values[k] = old_values[k];
    }
  }
  std::int64_t rejected = 0;
  std::size_t w = 0;
  const Offsets& off = offsets();
  for (std::int64_t j = 0; j < nscan; ++j) {
    const std::int64_t b = (*blocks)[std::size_t(j)];
    const Index3 origin = grid.block_origin(b);
    for (int i : candidates[std::size_t(j)]) {
      const std::int64_t k = b * kBlockVoxels + i;
      const Index3 n = origin + Index3(i % kBlockSize, (i / kBlockSize) % kBlockSize, i / (kBlockSize * kBlockSize));
      Neighborhood27 bits = 0;
      for (int j = 0; j < 27; ++j)
        if (j != 13 && grid.value(new_values, n + off.d[std::size_t(j)]) < Real(0)) bits |= 1u << j;
      const Real target = wanted[w++];
      if (is_simple_point(bits)) {
        new_values[k] = target;
      } else {
        new_values[k] = old_values[k] < Real(0) ? -epsilon : epsilon;
        ++rejected;
        if (refused != nullptr) refused->push_back(n);
      }
    }
  }
  return rejected;
}

namespace {

struct UnionFind {
  std::vector<std::int64_t> parent;
  explicit UnionFind(std::int64_t n) : parent(std::size_t(n)) { std::iota(parent.begin(), parent.end(), 0); }
  std::int64_t find(std::int64_t x) {
    while (parent[std::size_t(x)] != x) {
      parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
      x = parent[std::size_t(x)];
    }
    return x;
  }
  void unite(std::int64_t a, std::int64_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
  }
};

} // namespace

template <typename Real>
int count_components(const LevelSetT<Real>& phi, bool inside) {
  const SparseGrid<Real>& grid = phi.grid();
  const GridGeometry& g = grid.geometry();
  const std::int64_t nvox = grid.block_count() * kBlockVoxels;
  const std::int64_t ntable = std::int64_t(grid.table().size());
  const std::int64_t exterior = nvox + ntable;
  UnionFind uf(exterior + 1);
  auto member = [&](Real v) { return inside ? v < Real(0) : !(v < Real(0)); };
  // node id: allocated voxel -> slot*512+local; unallocated block -> nvox + table index; beyond domain -> exterior
  auto node_id = [&](const Index3& n) -> std::int64_t {
    if (!g.contains(n)) return exterior;
    const Index3 bc(n.x >> kBlockLog2, n.y >> kBlockLog2, n.z >> kBlockLog2);
    const std::int32_t e = grid.entry(bc);
    if (e < 0) return nvox + std::int64_t(grid.table_index(bc));
    const int m = kBlockSize - 1;
    return std::int64_t(e) * kBlockVoxels + local_index(n.x & m, n.y & m, n.z & m);
  };
  const Offsets& off = offsets();
  const auto& adj = inside ? off.adj26[13] : off.adj6[13];
  (void)adj;
  std::vector<int> dirs;
  for (int j = 0; j < 27; ++j) {
    if (j == 13) continue;
    const Index3 e = glm::abs(off.d[std::size_t(j)]);
    if (inside || e.x + e.y + e.z == 1) dirs.push_back(j);
  }
  for (std::int64_t b = 0; b < grid.block_count(); ++b) {
    const Index3 o = grid.block_origin(b);
    for (int i = 0; i < kBlockVoxels; ++i) {
      const Index3 n = o + Index3(i % kBlockSize, (i / kBlockSize) % kBlockSize, i / (kBlockSize * kBlockSize));
      if (!g.contains(n) || !member(grid.block_values(b)[i])) continue;
      const std::int64_t id = b * kBlockVoxels + i;
      for (int j : dirs) {
        const Index3 m = n + off.d[std::size_t(j)];
        const std::int64_t other = node_id(m);
        if (other == exterior) {
          if (!inside) uf.unite(id, exterior);
          continue;
        }
        if (member(grid.value(m))) uf.unite(id, other);
      }
    }
  }
  // unallocated blocks of the right sign: connect to neighbouring unallocated blocks and the exterior
  const Index3 bd = grid.block_dims();
  for (int z = 0; z < bd.z; ++z)
    for (int y = 0; y < bd.y; ++y)
      for (int x = 0; x < bd.x; ++x) {
        const Index3 bc(x, y, z);
        const std::int32_t e = grid.entry(bc);
        if (e >= 0 || member(grid.background_of(e)) == false) continue;
        const std::int64_t id = nvox + std::int64_t(grid.table_index(bc));
        for (int j : dirs) {
          const Index3 c = bc + off.d[std::size_t(j)];
          if (!grid.block_in_range(c)) {
            if (!inside) uf.unite(id, exterior);
            continue;
          }
          const std::int32_t f = grid.entry(c);
          if (f < 0 && member(grid.background_of(f))) uf.unite(id, nvox + std::int64_t(grid.table_index(c)));
        }
      }
  // count roots among members
  std::vector<char> is_root(std::size_t(exterior + 1), 0);
  int count = 0;
  auto visit = [&](std::int64_t id) {
    const std::int64_t r = uf.find(id);
    if (!is_root[std::size_t(r)]) {
      is_root[std::size_t(r)] = 1;
      ++count;
    }
  };
  for (std::int64_t b = 0; b < grid.block_count(); ++b) {
    const Index3 o = grid.block_origin(b);
    for (int i = 0; i < kBlockVoxels; ++i) {
      const Index3 n = o + Index3(i % kBlockSize, (i / kBlockSize) % kBlockSize, i / (kBlockSize * kBlockSize));
      if (g.contains(n) && member(grid.block_values(b)[i])) visit(b * kBlockVoxels + i);
    }
  }
  for (std::int64_t t = 0; t < ntable; ++t) {
    const std::int32_t e = grid.table()[std::size_t(t)];
    if (e < 0 && member(grid.background_of(e))) visit(nvox + t);
  }
  return count;
}

template std::int64_t preserve_topology<float>(const SparseGrid<float>&, const float*, float*, float,
                                               std::vector<Index3>*, const std::vector<std::int64_t>*);
template std::int64_t preserve_topology<double>(const SparseGrid<double>&, const double*, double*, double,
                                                std::vector<Index3>*, const std::vector<std::int64_t>*);
template int count_components<float>(const LevelSetT<float>&, bool);
template int count_components<double>(const LevelSetT<double>&, bool);

} // namespace levelset::numerics
