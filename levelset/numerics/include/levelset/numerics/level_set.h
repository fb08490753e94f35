#pragma once
/// @file level_set.h
/// @brief The 3D narrow-band level set: a signed distance function phi (negative inside)
/// stored only in 8^3 blocks near the zero level set, clamped to +-background elsewhere.
///
/// Build it from an SdfSource (`LevelSet::from_source`), evolve it with `Evolution`
/// (evolution.h), query it through `sampler()` (a FieldSampler with trilinear
/// interpolation), save/load it with `save()` / `LevelSet::load()`.
///
/// Example:
/// @code
///   levelset::numerics::GridGeometry g{origin, h, dims};
///   auto phi = levelset::numerics::LevelSet::from_source(g, 3.0, sphere);   // float values
///   levelset::numerics::Motion m;  m.curvature_coefficient = 1.0;           // speed -kappa
///   auto s = phi.sampler(&m);  double d = s.value(p);  Vec3 v = s.velocity(p);
/// @endcode

#include "levelset/numerics/field_sampler.h"
#include "levelset/base/interrupter.h"
#include "levelset/numerics/sdf_source.h"
#include "levelset/numerics/sparse_grid.h"

#include "levelset/base/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace levelset::numerics {

/// External velocity field V(x, t) for the convection term.
using VelocityField = std::function<Vec3(const Vec3& position, double time)>;

/// Motion terms of  phi_t + V.grad(phi) + F |grad phi| = 0  with normal speed
/// F = a - b * kappa (or a - b * (kappa - mean kappa) when volume preserving).
struct Motion {
  VelocityField velocity;            ///< convection V(x, t); empty = none
  double normal_speed = 0.0;         ///< a: constant speed along the outward normal
  double curvature_coefficient = 0.0; ///< b >= 0: speed -b * kappa (mean curvature flow)
  bool volume_preserving = false;    ///< use -b * (kappa - mean kappa over the interface)
  /// Mean curvature over the interface, filled in by the evolution when volume_preserving.
  double mean_curvature = 0.0;

  [[nodiscard]] bool has_convection() const { return static_cast<bool>(velocity); }
};

/// Thrown when a level-set stream is malformed.
class LevelSetFormatError : public Error {
public:
  explicit LevelSetFormatError(std::string message) : Error(ErrorKind::BadInput, std::move(message)) {}
};

/// Node quantities of one time level, laid out like SparseGrid::values() (slot * 512 +
/// local index): per node the central-difference gradient (x, y, z) and the mean curvature
/// (clamped to |kappa| <= 1/h), in the level set's value type. Computed once per time level
/// by compute_node_fields() so that point queries interpolate 8 stored nodes instead of
/// evaluating a 27-point stencil at each of the 8 corners; the values are exactly those
/// LevelSetSampler::node_gradient() / node_curvature() compute on the fly.
template <typename Real>
struct NodeFieldsT {
  std::vector<std::array<Real, 4>> nodes;
};
using NodeFields = NodeFieldsT<float>;

/// Fills `out` (resized to the grid's node count) from `values` (laid out like grid.values()),
/// block by block in parallel.
template <typename Real>
void compute_node_fields(const SparseGrid<Real>& grid, const Real* values, NodeFieldsT<Real>& out);

/// FieldSampler over one time level of a narrow-band level set: trilinear interpolation
/// of node values, of central-difference node gradients and of node curvatures.
/// Holds pointers to the grid and the value array, which must outlive it. Thread-safe.
template <typename Real>
class LevelSetSampler final : public FieldSampler {
public:
  /// @param values array laid out like grid.values() (the current values or an RK stage buffer)
  /// @param motion optional motion terms for velocity(); null = velocity is zero
  /// @param fields optional precomputed node gradients and curvatures of `values`
  ///        (compute_node_fields(); must outlive the sampler); null = computed per query
  LevelSetSampler(const SparseGrid<Real>& grid, const Real* values, const Motion* motion, double time,
                  const NodeFieldsT<Real>* fields = nullptr)
      : grid_(&grid), values_(values), motion_(motion), time_(time), fields_(fields) {}

  [[nodiscard]] double value(const Vec3& p) const override;
  [[nodiscard]] Vec3 gradient(const Vec3& p) const override;
  /// Interpolated node curvatures, each clamped to |kappa| <= 1/h.
  [[nodiscard]] double curvature(const Vec3& p) const override;
  [[nodiscard]] Vec3 velocity(const Vec3& p) const override;
  /// value(), gradient() and, with `with_curvature`, curvature() at p in one pass over the 8
  /// corners (each result exactly what the single query returns).
  [[nodiscard]] FieldSample sample(const Vec3& p, bool with_curvature = true) const override;
  [[nodiscard]] const GridGeometry& geometry() const override { return grid_->geometry(); }

  /// Node-level quantities (index space), used by the interpolants and diagnostics.
  [[nodiscard]] double node_value(const Index3& ijk) const { return double(grid_->value(values_, ijk)); }
  [[nodiscard]] Vec3 node_gradient(const Index3& ijk) const;
  [[nodiscard]] double node_curvature(const Index3& ijk) const;
  [[nodiscard]] double time() const { return time_; }

private:
  /// Gradient x, y, z and curvature of node ijk: from the fields, or by the stencils.
  [[nodiscard]] std::array<Real, 4> node_field(const Index3& ijk) const;

  const SparseGrid<Real>* grid_;
  const Real* values_;
  const Motion* motion_;
  double time_;
  const NodeFieldsT<Real>* fields_;
};

/// What band upkeep needs to know of one block's values (LevelSetT::update_band()).
struct BlockBandStats {
  std::int32_t active = 0;   ///< nodes inside the domain with |phi| < background (band nodes)
  std::int32_t negative = 0; ///< nodes with phi < 0: a freed block keeps the majority's sign
  std::uint32_t faces = 0;   ///< bit neighbor_index(d) set: a band node on the block's side facing d
};

/// The band statistics of the 512 values `v` of slot b (laid out like a block of grid.values()).
/// Cheap on values still in cache: the update kernels call it on the block they just wrote.
template <typename Real>
[[nodiscard]] BlockBandStats block_band_stats(const SparseGrid<Real>& grid, std::int64_t b, const Real* v) {
  const Real bg = grid.background();
  const Index3 o = grid.block_origin(b), dims = grid.geometry().dims;
  const int nx = std::min(kBlockSize, dims.x - o.x), ny = std::min(kBlockSize, dims.y - o.y),
            nz = std::min(kBlockSize, dims.z - o.z);
  constexpr int last = kBlockSize - 1;
  // rows[y class][z class]: bit 0 a band node in such a row, bit 1 one at x = 0, bit 2 at x = 7
  // (class 0: the first layer, 1: inner layers, 2: the last layer).
  std::uint32_t rows[3][3] = {};
  BlockBandStats s;
  const bool whole = nx == kBlockSize && ny == kBlockSize && nz == kBlockSize;
  for (int z = 0; z < kBlockSize; ++z)
    for (int y = 0; y < kBlockSize; ++y) {
      const Real* r = v + local_index(0, y, z);
      int band = 0, negative = 0;
      if (whole) {
        for (int x = 0; x < kBlockSize; ++x) {
          band += std::abs(r[x]) < bg ? 1 : 0;
          negative += r[x] < Real(0) ? 1 : 0;
        }
      } else {
        for (int x = 0; x < kBlockSize; ++x) {
          band += y < ny && z < nz && x < nx && std::abs(r[x]) < bg ? 1 : 0;
          negative += r[x] < Real(0) ? 1 : 0;
        }
      }
      s.negative += negative;
      if (band == 0) continue;
      s.active += band;
      const bool first = std::abs(r[0]) < bg, end = nx == kBlockSize && std::abs(r[last]) < bg;
      const int yc = y == 0 ? 0 : (y == last ? 2 : 1), zc = z == 0 ? 0 : (z == last ? 2 : 1);
      rows[yc][zc] |= 1u | (first ? 2u : 0u) | (end ? 4u : 0u);
    }
  // Side d needs a band node whose coordinate is 0 (d < 0) or 7 (d > 0) on every axis where d != 0.
  const auto classes = [](int d) { return d < 0 ? 1u : (d > 0 ? 4u : 7u); }; // y/z classes allowed
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const std::uint32_t xbit = dx < 0 ? 2u : (dx > 0 ? 4u : 1u);
        bool found = false;
        for (int zc = 0; zc < 3; ++zc)
          for (int yc = 0; yc < 3; ++yc)
            found = found || ((classes(dy) >> yc & 1u) && (classes(dz) >> zc & 1u) && (rows[yc][zc] & xbit));
        if (found) s.faces |= 1u << neighbor_index(dx, dy, dz);
      }
  return s;
}

/// Band half-widths (voxels) a level set accepts, and its state files hold.
inline constexpr double kMinBandHalfWidth = 2.0;
inline constexpr double kMaxBandHalfWidth = 64.0;

/// Narrow-band signed distance field on a block-sparse grid.
/// @tparam Real float (default, `LevelSet`) or double (`LevelSetD`).
template <typename Real>
class LevelSetT {
public:
  using value_type = Real;

  /// An empty level set (everything outside) on `geometry`.
  /// @param half_width band half-width in voxels, in [kMinBandHalfWidth, kMaxBandHalfWidth]
  ///        (3 is the usual choice; the stored values are clamped to +-half_width * spacing).
  LevelSetT(const GridGeometry& geometry, double half_width);

  /// Builds phi from `source`: activates the blocks within the band around its seed points,
  /// evaluates signed_distance() at their nodes in parallel, grows the band until it is
  /// closed, and sets the sign of the unallocated blocks by flood fill from the domain
  /// boundary (which is outside). Throws std::invalid_argument on a bad grid or band.
  static LevelSetT from_source(const GridGeometry& geometry, double half_width, const SdfSource& source,
                               Interrupter* interrupter = nullptr);

  [[nodiscard]] const GridGeometry& geometry() const { return grid_.geometry(); }
  /// Band half-width in voxels.
  [[nodiscard]] double half_width() const { return half_width_; }
  /// Band half-width in world units: |phi| is clamped to this.
  [[nodiscard]] Real background() const { return grid_.background(); }
  [[nodiscard]] SparseGrid<Real>& grid() { return grid_; }
  [[nodiscard]] const SparseGrid<Real>& grid() const { return grid_; }

  /// phi at node ijk (any ijk; +background beyond the grid).
  [[nodiscard]] Real value(const Index3& ijk) const { return grid_.value(ijk); }
  /// Nodes inside the domain with |phi| < background (the narrow band proper).
  [[nodiscard]] std::int64_t active_voxel_count() const;
  /// Allocated blocks (each holds 512 nodes).
  [[nodiscard]] std::int64_t block_count() const { return grid_.block_count(); }

  /// Band upkeep after the values changed: allocates the blocks the band has grown into
  /// (filled with the far-field value, or from `source` when given) and frees the blocks
  /// with no band node left. Returns the number of blocks added + removed.
  std::int64_t update_band(const SdfSource* source = nullptr);
  /// The same from the band statistics of every slot (block_band_stats() of the current
  /// values, one per block in slot order), which the update kernels collect as they write.
  std::int64_t update_band(const std::vector<BlockBandStats>& stats, const SdfSource* source = nullptr);

  /// Sets nodes beyond the domain (in partially covered boundary blocks) to +background
  /// and clamps all values to [-background, background].
  void clamp_values();

  /// A FieldSampler on the current values (velocity from `motion`, may be null).
  [[nodiscard]] LevelSetSampler<Real> sampler(const Motion* motion = nullptr, double time = 0.0) const {
    return LevelSetSampler<Real>(grid_, grid_.values().data(), motion, time);
  }

  /// Binary serialisation: magic "SLTXLSET", version, value size, geometry, half-width,
  /// the coarse sign table and every block; little-endian. load() validates everything
  /// and throws LevelSetFormatError on malformed input. A stream saved with one value
  /// type loads into either.
  void save(std::ostream& out) const;
  static LevelSetT load(std::istream& in);

  /// Writes phi on the plane `axis` (0 = x, 1 = y, 2 = z) = `index` as CSV with header
  /// "i,j,x,y,phi" (i, j the two other axes in increasing order, x, y their world coords).
  void write_slice_csv(std::ostream& out, int axis, int index) const;

private:
  SparseGrid<Real> grid_;
  double half_width_ = 3.0;
};

using LevelSet = LevelSetT<float>;   ///< float values (the default: half the memory traffic)
using LevelSetD = LevelSetT<double>; ///< double values

extern template class LevelSetSampler<float>;
extern template class LevelSetSampler<double>;
extern template class LevelSetT<float>;
extern template class LevelSetT<double>;

} // namespace levelset::numerics
