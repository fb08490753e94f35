#include "levelset/numerics/level_set.h"
#include "levelset/base/error.h"

#include "node_field.h"

#include "levelset/base/parallel.h"
#include "levelset/numerics/schemes.h"
#include "levelset/numerics/stencils.h"
#include "levelset/numerics/trilinear.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <deque>
#include <istream>
#include <limits>
#include <ostream>

namespace levelset::numerics {

// ---------------------------------------------------------------------------------------
// LevelSetSampler

template <typename Real>
std::array<Real, 4> LevelSetSampler<Real>::node_field(const Index3& n) const {
  const std::int64_t o = grid_->node_offset(n);
  if (o < 0) return {}; // unallocated: far field, every difference zero
  if (fields_ != nullptr) return fields_->nodes[std::size_t(o)];
  Real box[27];
  gather_box(*grid_, values_, n, box);
  return detail::central_node_field(box + neighbor_index(0, 0, 0), 3, 9, Real(1.0 / grid_->geometry().spacing));
}

template <typename Real>
Vec3 LevelSetSampler<Real>::node_gradient(const Index3& n) const {
  const std::array<Real, 4> f = node_field(n);
  return Vec3(double(f[0]), double(f[1]), double(f[2]));
}

template <typename Real>
double LevelSetSampler<Real>::node_curvature(const Index3& n) const {
  return double(node_field(n)[3]);
}

template <typename Real>
FieldSample LevelSetSampler<Real>::sample(const Vec3& p, bool with_curvature) const {
  const Vec3 q = grid_->geometry().world_to_index(p);
  const Vec3 fl = glm::floor(q);
  const Index3 i0(fl);
  const Vec3 f = q - fl;
  FieldSample out;
  // The 8 corners lie in one allocated block unless the cell straddles a block face.
  constexpr int m = kBlockSize - 1;
  std::int64_t base = -1;
  if ((i0.x & m) < m && (i0.y & m) < m && (i0.z & m) < m) base = grid_->node_offset(i0);
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? f.x : 1.0 - f.x) * (dy ? f.y : 1.0 - f.y) * (dz ? f.z : 1.0 - f.z);
    if (w == 0.0) continue; // not read: q may lie on the grid's upper face
    const Index3 n = i0 + Index3(dx, dy, dz);
    const std::int64_t o = base >= 0 ? base + local_index(dx, dy, dz) : grid_->node_offset(n);
    if (o < 0) {
      out.value += double(grid_->value(values_, n)) * w; // the far field: no gradient, no curvature
      continue;
    }
    out.value += double(values_[o]) * w;
    std::array<Real, 4> nf;
    if (fields_ != nullptr) {
      nf = fields_->nodes[std::size_t(o)];
    } else {
      Real box[27];
      gather_box(*grid_, values_, n, box);
      nf = detail::central_node_field(box + neighbor_index(0, 0, 0), 3, 9, Real(1.0 / grid_->geometry().spacing));
    }
    out.gradient += Vec3(double(nf[0]), double(nf[1]), double(nf[2])) * w;
    if (with_curvature) out.curvature += double(nf[3]) * w;
  }
  return out;
}

template <typename Real>
double LevelSetSampler<Real>::value(const Vec3& p) const {
  const Vec3 q = grid_->geometry().world_to_index(p);
  return trilinear<double>(q, [this](const Index3& n) { return node_value(n); });
}

template <typename Real>
Vec3 LevelSetSampler<Real>::gradient(const Vec3& p) const {
  return sample(p, false).gradient;
}

template <typename Real>
double LevelSetSampler<Real>::curvature(const Vec3& p) const {
  return sample(p, true).curvature;
}

template <typename Real>
void compute_node_fields(const SparseGrid<Real>& grid, const Real* values, NodeFieldsT<Real>& out) {
  out.nodes.resize(std::size_t(grid.block_count()) * kBlockVoxels);
  const Real inv_h = Real(1.0 / grid.geometry().spacing), bg = grid.background();
  parallel_for(0, grid.block_count(), 4, [&](std::int64_t b) {
    alignas(64) Real tile[kTileVoxels];
    gather_tile<1>(grid, values, b, tile);
    std::array<Real, 4>* f = out.nodes.data() + b * kBlockVoxels;
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y) {
        const Real* row = tile + tile_index(0, y, z);
        detail::node_fields_of_row(row, bg, inv_h, f + local_index(0, y, z));
      }
  });
}

template <typename Real>
Vec3 LevelSetSampler<Real>::velocity(const Vec3& p) const {
  if (motion_ == nullptr) return Vec3(0.0);
  Vec3 v(0.0);
  if (motion_->has_convection()) v = motion_->velocity(p, time_);
  if (motion_->normal_speed != 0.0 || motion_->curvature_coefficient != 0.0) {
    const FieldSample s = sample(p, motion_->curvature_coefficient != 0.0);
    const Vec3& g = s.gradient;
    const double len = glm::length(g);
    if (len > 0.0) {
      double kappa = s.curvature;
      if (motion_->volume_preserving) kappa -= motion_->mean_curvature;
      const double speed = motion_->normal_speed - motion_->curvature_coefficient * kappa;
      v += (speed / len) * g;
    }
  }
  return v;
}

// ---------------------------------------------------------------------------------------
// LevelSetT

template <typename Real>
LevelSetT<Real>::LevelSetT(const GridGeometry& geometry, double half_width) : half_width_(half_width) {
  if (!(half_width >= kMinBandHalfWidth) || !(half_width <= kMaxBandHalfWidth))
    throw usage_error("LevelSet: band half-width must be in [2, 64] voxels");
  grid_ = SparseGrid<Real>(geometry, Real(half_width * geometry.spacing));
  grid_.update_neighbors();
}

template <typename Real>
std::int64_t LevelSetT<Real>::active_voxel_count() const {
  const std::int64_t n = grid_.block_count();
  std::vector<std::int64_t> counts(std::size_t(n), 0);
  parallel_for(0, n, 16, [&](std::int64_t b) {
    counts[std::size_t(b)] = block_band_stats(grid_, b, grid_.block_values(b)).active;
  });
  std::int64_t total = 0;
  for (std::int64_t c : counts) total += c;
  return total;
}

template <typename Real>
void LevelSetT<Real>::clamp_values() {
  const Real bg = grid_.background();
  const Index3 dims = geometry().dims;
  parallel_for(0, grid_.block_count(), 16, [&](std::int64_t b) {
    const Index3 o = grid_.block_origin(b);
    Real* v = grid_.block_values(b);
    const bool edge = o.x + kBlockSize > dims.x || o.y + kBlockSize > dims.y || o.z + kBlockSize > dims.z;
    for (int i = 0; i < kBlockVoxels; ++i) v[i] = std::clamp(v[i], -bg, bg);
    if (!edge) return;
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x)
          if (o.x + x >= dims.x || o.y + y >= dims.y || o.z + z >= dims.z) v[local_index(x, y, z)] = bg;
  });
}

namespace {

/// Fills block b's nodes from an SDF source (clamped to the band).
template <typename Real>
void fill_from_source(SparseGrid<Real>& grid, std::int64_t b, const SdfSource& source) {
  const GridGeometry& g = grid.geometry();
  const Index3 o = grid.block_origin(b);
  const Real bg = grid.background();
  Real* v = grid.block_values(b);
  for (int z = 0; z < kBlockSize; ++z)
    for (int y = 0; y < kBlockSize; ++y)
      for (int x = 0; x < kBlockSize; ++x) {
        const Index3 n = o + Index3(x, y, z);
        Real d = bg;
        if (g.contains(n)) {
          const double s = source.signed_distance(g.node_to_world(n));
          d = std::isfinite(s) ? Real(std::clamp(s, -double(bg), double(bg))) : bg;
        }
        v[local_index(x, y, z)] = d;
      }
}

} // namespace

template <typename Real>
std::int64_t LevelSetT<Real>::update_band(const SdfSource* source) {
  std::vector<BlockBandStats> stats(std::size_t(grid_.block_count()));
  parallel_for(0, grid_.block_count(), 8, [&](std::int64_t b) {
    stats[std::size_t(b)] = block_band_stats(grid_, b, grid_.block_values(b));
  });
  return update_band(stats, source);
}

template <typename Real>
std::int64_t LevelSetT<Real>::update_band(const std::vector<BlockBandStats>& stats, const SdfSource* source) {
  const std::int64_t n = grid_.block_count();
  if (std::int64_t(stats.size()) != n) throw internal_error("update_band: one statistic per block expected");
  std::vector<char> keep(std::size_t(n), 0), inside(std::size_t(n), 0);
  std::vector<std::uint32_t> faces(std::size_t(n), 0);
  for (std::int64_t b = 0; b < n; ++b) {
    const BlockBandStats& s = stats[std::size_t(b)];
    keep[std::size_t(b)] = s.active > 0;
    inside[std::size_t(b)] = s.negative * 2 > kBlockVoxels;
    faces[std::size_t(b)] = s.faces;
  }
  // Keep blocks with band nodes, and blocks a neighbour's band touches.
  std::vector<std::size_t> to_add;
  for (std::int64_t b = 0; b < n; ++b) {
    const std::uint32_t bits = faces[std::size_t(b)];
    if (bits == 0) continue;
    const auto& nb = grid_.neighbors(b);
    for (int d = 0; d < 27; ++d) {
      if (!(bits & (1u << d))) continue;
      const std::int32_t e = nb[std::size_t(d)];
      if (e >= 0) {
        keep[std::size_t(e)] = 1;
      } else {
        const Index3 bc = grid_.block_coord(b) + Index3(d % 3 - 1, (d / 3) % 3 - 1, d / 9 - 1);
        if (grid_.block_in_range(bc)) to_add.push_back(grid_.table_index(bc));
      }
    }
  }
  std::sort(to_add.begin(), to_add.end());
  to_add.erase(std::unique(to_add.begin(), to_add.end()), to_add.end());

  std::int64_t removed = 0;
  for (char k : keep) removed += k ? 0 : 1;
  if (removed > 0) grid_.remove_blocks(keep, inside);

  const std::int64_t first_new = grid_.block_count();
  const Index3 bd = grid_.block_dims();
  for (std::size_t t : to_add) {
    const Index3 bc(int(t % std::size_t(bd.x)), int((t / std::size_t(bd.x)) % std::size_t(bd.y)),
                    int(t / (std::size_t(bd.x) * std::size_t(bd.y))));
    const std::int32_t e = grid_.entry(bc);
    grid_.add_block(bc, grid_.background_of(e));
  }
  if (source != nullptr)
    parallel_for(first_new, grid_.block_count(), 1,
                 [&](std::int64_t b) { fill_from_source(grid_, b, *source); });
  grid_.update_neighbors();
  return removed + std::int64_t(to_add.size());
}

template <typename Real>
LevelSetT<Real> LevelSetT<Real>::from_source(const GridGeometry& geometry, double half_width,
                                             const SdfSource& source, Interrupter* interrupter) {
  LevelSetT ls(geometry, half_width);
  SparseGrid<Real>& grid = ls.grid_;
  if (interrupter) interrupter->start("signed distance");
  // 1. Blocks within the band (plus one voxel) of every seed point.
  const double reach = (half_width + 1.0) * geometry.spacing;
  std::vector<std::size_t> wanted;
  for (const Vec3& p : source.seed_points()) {
    const Vec3 lo = geometry.world_to_index(p - Vec3(reach)), hi = geometry.world_to_index(p + Vec3(reach));
    const Index3 blo = glm::max(Index3(glm::floor(lo)) / kBlockSize, Index3(0));
    const Index3 bhi = glm::min(Index3(glm::floor(hi)) / kBlockSize, grid.block_dims() - Index3(1));
    if (hi.x < 0 || hi.y < 0 || hi.z < 0) continue;
    for (int z = blo.z; z <= bhi.z; ++z)
      for (int y = blo.y; y <= bhi.y; ++y)
        for (int x = blo.x; x <= bhi.x; ++x) wanted.push_back(grid.table_index(Index3(x, y, z)));
  }
  std::sort(wanted.begin(), wanted.end());
  wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
  const Index3 bd = grid.block_dims();
  for (std::size_t t : wanted)
    grid.add_block(Index3(int(t % std::size_t(bd.x)), int((t / std::size_t(bd.x)) % std::size_t(bd.y)),
                          int(t / (std::size_t(bd.x) * std::size_t(bd.y)))),
                   grid.background());
  const std::int64_t n = grid.block_count();
  parallel_for(0, n, 1, [&](std::int64_t b) { fill_from_source(grid, b, source); });
  grid.update_neighbors();
  check_interrupt(interrupter, 50.0);
  // 2. Grow the band until it is closed (the seeds may be sparse).
  for (int iteration = 0; iteration < 1024; ++iteration) {
    const std::int64_t changes = ls.update_band(&source);
    check_interrupt(interrupter);
    if (changes == 0) break;
  }
  // 3. Far-field sign: unallocated blocks reachable from the domain boundary are outside.
  std::vector<std::int32_t>& table = grid.table();
  std::vector<char> reached(table.size(), 0);
  std::deque<Index3> queue;
  for (int z = 0; z < bd.z; ++z)
    for (int y = 0; y < bd.y; ++y)
      for (int x = 0; x < bd.x; ++x) {
        if (x != 0 && y != 0 && z != 0 && x != bd.x - 1 && y != bd.y - 1 && z != bd.z - 1) continue;
        const std::size_t t = grid.table_index(Index3(x, y, z));
        if (table[t] < 0 && !reached[t]) {
          reached[t] = 1;
          queue.emplace_back(x, y, z);
        }
      }
  static const Index3 steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!queue.empty()) {
    const Index3 c = queue.front();
    queue.pop_front();
    for (const Index3& s : steps) {
      const Index3 m = c + s;
      if (!grid.block_in_range(m)) continue;
      const std::size_t t = grid.table_index(m);
      if (table[t] < 0 && !reached[t]) {
        reached[t] = 1;
        queue.push_back(m);
      }
    }
  }
  for (std::size_t t = 0; t < table.size(); ++t)
    if (table[t] < 0) table[t] = reached[t] ? SparseGrid<Real>::kOutside : SparseGrid<Real>::kInside;
  grid.update_neighbors();
  ls.clamp_values();
  if (interrupter) interrupter->end();
  return ls;
}

// ---------------------------------------------------------------------------------------
// Serialisation

namespace {

constexpr char kMagic[8] = {'S', 'L', 'T', 'X', 'L', 'S', 'E', 'T'};
constexpr std::uint32_t kFormatVersion = 1;

static_assert(std::endian::native == std::endian::little, "level-set IO assumes a little-endian host");

template <typename T>
void put(std::ostream& out, T v) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  out.write(bytes, sizeof(T));
}

template <typename T>
T get(std::istream& in, const char* what) {
  char bytes[sizeof(T)];
  in.read(bytes, sizeof(T));
  if (in.gcount() != std::streamsize(sizeof(T)))
    throw LevelSetFormatError(std::string("level set stream: unexpected end of data reading ") + what);
  T v;
  std::memcpy(&v, bytes, sizeof(T));
  return v;
}

} // namespace

template <typename Real>
void LevelSetT<Real>::save(std::ostream& out) const {
  const GridGeometry& g = geometry();
  out.write(kMagic, 8);
  put<std::uint32_t>(out, kFormatVersion);
  put<std::uint32_t>(out, std::uint32_t(sizeof(Real)));
  put<double>(out, g.origin.x);
  put<double>(out, g.origin.y);
  put<double>(out, g.origin.z);
  put<double>(out, g.spacing);
  put<std::int32_t>(out, g.dims.x);
  put<std::int32_t>(out, g.dims.y);
  put<std::int32_t>(out, g.dims.z);
  put<double>(out, half_width_);
  const auto& table = grid_.table();
  put<std::uint64_t>(out, table.size());
  std::vector<char> codes(table.size());
  for (std::size_t t = 0; t < table.size(); ++t)
    codes[t] = table[t] >= 0 ? char(2) : (table[t] == SparseGrid<Real>::kInside ? char(1) : char(0));
  out.write(codes.data(), std::streamsize(codes.size()));
  put<std::uint64_t>(out, std::uint64_t(grid_.block_count()));
  for (std::int64_t b = 0; b < grid_.block_count(); ++b) {
    const Index3 bc = grid_.block_coord(b);
    put<std::int32_t>(out, bc.x);
    put<std::int32_t>(out, bc.y);
    put<std::int32_t>(out, bc.z);
    out.write(reinterpret_cast<const char*>(grid_.block_values(b)), std::streamsize(sizeof(Real) * kBlockVoxels));
  }
  if (!out) throw internal_error("level set: write failed");
}

template <typename Real>
LevelSetT<Real> LevelSetT<Real>::load(std::istream& in) {
  char magic[8];
  in.read(magic, 8);
  if (in.gcount() != 8 || std::memcmp(magic, kMagic, 8) != 0)
    throw LevelSetFormatError("level set stream: bad magic (expected SLTXLSET)");
  const auto version = get<std::uint32_t>(in, "version");
  if (version != kFormatVersion)
    throw LevelSetFormatError("level set stream: unsupported version " + std::to_string(version));
  const auto value_size = get<std::uint32_t>(in, "value size");
  if (value_size != 4 && value_size != 8)
    throw LevelSetFormatError("level set stream: value size must be 4 or 8, found " + std::to_string(value_size));
  GridGeometry g;
  g.origin.x = get<double>(in, "origin");
  g.origin.y = get<double>(in, "origin");
  g.origin.z = get<double>(in, "origin");
  g.spacing = get<double>(in, "spacing");
  g.dims.x = get<std::int32_t>(in, "dims");
  g.dims.y = get<std::int32_t>(in, "dims");
  g.dims.z = get<std::int32_t>(in, "dims");
  const double half_width = get<double>(in, "half-width");
  if (!std::isfinite(g.origin.x) || !std::isfinite(g.origin.y) || !std::isfinite(g.origin.z) ||
      !std::isfinite(g.spacing) || !(g.spacing > 0.0))
    throw LevelSetFormatError("level set stream: bad origin or spacing");
  constexpr int kMaxDim = 1 << 16;
  if (g.dims.x <= 0 || g.dims.y <= 0 || g.dims.z <= 0 || g.dims.x > kMaxDim || g.dims.y > kMaxDim ||
      g.dims.z > kMaxDim)
    throw LevelSetFormatError("level set stream: grid dimensions out of range");
  if (!(half_width >= kMinBandHalfWidth && half_width <= kMaxBandHalfWidth))
    throw LevelSetFormatError("level set stream: band half-width out of range");
  LevelSetT ls(g, half_width);
  SparseGrid<Real>& grid = ls.grid_;
  const auto table_size = get<std::uint64_t>(in, "table size");
  if (table_size != grid.table().size())
    throw LevelSetFormatError("level set stream: block table size " + std::to_string(table_size) +
                              " does not match the grid (" + std::to_string(grid.table().size()) + ")");
  std::vector<char> codes(table_size);
  in.read(codes.data(), std::streamsize(table_size));
  if (in.gcount() != std::streamsize(table_size))
    throw LevelSetFormatError("level set stream: unexpected end of data reading the block table");
  std::uint64_t allocated = 0;
  for (std::size_t t = 0; t < codes.size(); ++t) {
    if (codes[t] < 0 || codes[t] > 2) throw LevelSetFormatError("level set stream: bad block table entry");
    if (codes[t] == 2) ++allocated;
    grid.table()[t] = codes[t] == 1 ? SparseGrid<Real>::kInside : SparseGrid<Real>::kOutside;
  }
  const auto blocks = get<std::uint64_t>(in, "block count");
  if (blocks != allocated)
    throw LevelSetFormatError("level set stream: block count " + std::to_string(blocks) +
                              " does not match the table (" + std::to_string(allocated) + ")");
  std::vector<char> buffer(std::size_t(value_size) * kBlockVoxels);
  for (std::uint64_t i = 0; i < blocks; ++i) {
    Index3 bc;
    bc.x = get<std::int32_t>(in, "block coordinate");
    bc.y = get<std::int32_t>(in, "block coordinate");
    bc.z = get<std::int32_t>(in, "block coordinate");
    if (!grid.block_in_range(bc) || codes[grid.table_index(bc)] != 2 || grid.entry(bc) >= 0)
      throw LevelSetFormatError("level set stream: block " + std::to_string(i) + " has a bad or repeated coordinate");
    in.read(buffer.data(), std::streamsize(buffer.size()));
    if (in.gcount() != std::streamsize(buffer.size()))
      throw LevelSetFormatError("level set stream: unexpected end of data in block " + std::to_string(i));
    const std::int64_t b = grid.add_block(bc, Real(0));
    Real* v = grid.block_values(b);
    for (int k = 0; k < kBlockVoxels; ++k) {
      double d;
      if (value_size == 4) {
        float f;
        std::memcpy(&f, buffer.data() + 4 * k, 4);
        d = f;
      } else {
        std::memcpy(&d, buffer.data() + 8 * k, 8);
      }
      if (!std::isfinite(d)) throw LevelSetFormatError("level set stream: non-finite value in block " + std::to_string(i));
      v[k] = Real(d);
    }
  }
  grid.update_neighbors();
  ls.clamp_values();
  return ls;
}

template <typename Real>
void LevelSetT<Real>::write_slice_csv(std::ostream& out, int axis, int index) const {
  if (axis < 0 || axis > 2) throw usage_error("write_slice_csv: axis must be 0, 1 or 2");
  const GridGeometry& g = geometry();
  if (index < 0 || index >= g.dims[axis]) throw usage_error("write_slice_csv: slice index out of range");
  const int a = axis == 0 ? 1 : 0, c = axis == 2 ? 1 : 2;
  out << "i,j,x,y,phi\n";
  out.precision(9);
  for (int j = 0; j < g.dims[c]; ++j)
    for (int i = 0; i < g.dims[a]; ++i) {
      Index3 n(0);
      n[axis] = index;
      n[a] = i;
      n[c] = j;
      const Vec3 p = g.node_to_world(n);
      out << i << ',' << j << ',' << p[a] << ',' << p[c] << ',' << double(value(n)) << '\n';
    }
}

template class LevelSetSampler<float>;
template class LevelSetSampler<double>;
template void compute_node_fields<float>(const SparseGrid<float>&, const float*, NodeFieldsT<float>&);
template void compute_node_fields<double>(const SparseGrid<double>&, const double*, NodeFieldsT<double>&);
template class LevelSetT<float>;
template class LevelSetT<double>;

} // namespace levelset::numerics
