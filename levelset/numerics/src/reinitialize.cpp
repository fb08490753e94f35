#include "levelset/numerics/reinitialize.h"
#include "levelset/base/error.h"

#include "levelset/base/parallel.h"
#include "levelset/numerics/stencils.h"
#include "levelset/numerics/time_integration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace levelset::numerics {

namespace {

/// Per-node data of block b of phi0, written to sign[0..512) and dist[0..512): the sign used
/// in the PDE and, for nodes next to the interface, the Russo–Smereka distance estimate
/// D = phi0 / |grad phi0| (NaN elsewhere).
template <typename Real>
void prepare_block(const SparseGrid<Real>& grid, const Real* phi0, std::int64_t b, bool subcell_fix,
                   bool second_order, Real keep_tolerance, Real* sign, Real* dist) {
  alignas(64) Real tile[kTileVoxels];
  gather_tile<2>(grid, phi0, b, tile); // reads +-2 nodes (fourth-order gradient)
  const Real h = Real(grid.geometry().spacing), bg = grid.background();
  const std::ptrdiff_t strides[3] = {1, kTileStrideY, kTileStrideZ};
  Real* s = sign;
  Real* d = dist;
  for (int z = 0; z < kBlockSize; ++z)
    for (int y = 0; y < kBlockSize; ++y)
      for (int x = 0; x < kBlockSize; ++x) {
        const Real* c = tile + tile_index(x, y, z);
        const int i = local_index(x, y, z);
        const Real p = c[0];
        d[i] = std::numeric_limits<Real>::quiet_NaN();
        if (!subcell_fix) {
          s[i] = p / std::sqrt(p * p + h * h);
          continue;
        }
        s[i] = p < Real(0) ? Real(-1) : Real(1);
        bool near = p == Real(0);
        for (const std::ptrdiff_t st : strides)
          if (c[-st] * p < Real(0) || c[st] * p < Real(0)) near = true;
        if (!near) continue;
        // |grad phi0| by fourth-order central differences (O(h^4)), falling back to second
        // order where the wide stencil reaches the clamped far field. With the second-order
        // gradient alone, D = phi0 / |grad phi0| is off by O((h/R)^2) relative even when phi0
        // is an exact distance, so every reinitialisation moved the front (~1e-4 voxel at
        // R = 64 h, docs/numerics.md); with the fourth-order one a distance function is a
        // fixed point to O((h/R)^4).
        Real g4[3], g2[3];
        bool wide = true;
        for (int a = 0; a < 3; ++a) {
          const std::ptrdiff_t st = strides[a];
          const Real m2 = c[-2 * st], m1 = c[-st], q1 = c[st], q2 = c[2 * st];
          if (!(std::abs(m2) < bg) || !(std::abs(q2) < bg)) wide = false;
          g2[a] = (q1 - m1) * Real(0.5);
          g4[a] = (Real(8) * (q1 - m1) - (q2 - m2)) * Real(1.0 / 12.0);
        }
        const Real* g = wide && second_order ? g4 : g2; // h x gradient
        const Real gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if (!(gn > Real(1e-6) * h)) {
          d[i] = p;
          continue;
        }
        // Second-order correction: the zero of phi0 along the normal line x + t n solves
        // phi0 + t |g| + t^2 (n.H.n) / 2 = 0 (H: central-difference Hessian, h^2 units).
        Real nhn = Real(0);
        for (int a = 0; a < 3; ++a)
          for (int e = 0; e < 3; ++e) {
            const std::ptrdiff_t sa = strides[a], se = strides[e];
            const Real hab = a == e ? c[sa] - Real(2) * p + c[-sa]
                                    : (c[sa + se] - c[sa - se] - c[se - sa] + c[-sa - se]) * Real(0.25);
            nhn += g[a] * g[e] * hab;
          }
        nhn /= gn * gn;                       // n.H.n x h^2
        const Real gg = gn / h;               // |grad phi0|
        const Real cc = nhn / (h * h);        // n.H.n
        const Real disc = gg * gg - Real(2) * cc * p;
        Real dist_estimate = p / gg;
        if (second_order && disc > Real(0)) dist_estimate = Real(2) * p / (gg + std::sqrt(disc));
        // phi0 already a distance to within the tolerance: it is the better estimate
        d[i] = std::abs(gg - Real(1)) <= keep_tolerance ? p : dist_estimate;
      }
}

/// One forward-Euler pseudo-time step of the 8 nodes of a tile row (written to o[0..8)): the
/// Godunov upwind step of the PDE with scheme S, or at the nodes next to the interface (d
/// not NaN) the relaxation towards the subcell distance. The loop has no branch, so it
/// vectorises.
template <typename Real, SpatialScheme S>
void iterate_row(const Real* row, const Real* s, const Real* d, Real dtau, Real inv_h, Real bg, Real* o) {
  for (int x = 0; x < kBlockSize; ++x) {
    const Real* c = row + x;
    const Real c0 = c[0];
    // Far field (the node and its 6 neighbours clamped): its distance is >= the band, keep it.
    const Real nearest = std::min(std::min(std::abs(c0), std::min(std::abs(c[1]), std::abs(c[-1]))),
                                  std::min(std::min(std::abs(c[kTileStrideY]), std::abs(c[-kTileStrideY])),
                                           std::min(std::abs(c[kTileStrideZ]), std::abs(c[-kTileStrideZ]))));
    const bool outside = s[x] > Real(0);
    const auto axis = [&](std::ptrdiff_t st) {
      Real v[7], dm, dp;
      for (int k = 0; k < 7; ++k) v[k] = c[(k - 3) * st];
      one_sided_derivatives<S>(v, inv_h, dm, dp);
      return godunov_axis_sqr(outside, dm, dp);
    };
    const Real g2 = axis(1) + axis(kTileStrideY) + axis(kTileStrideZ);
    const Real upwinded = c0 - dtau * s[x] * (std::sqrt(g2) - Real(1));
    // subcell fix: relax towards the distance estimated from phi0
    const Real relaxed = c0 - dtau * inv_h * (s[x] * std::abs(c0) - d[x]);
    const Real next = d[x] == d[x] ? relaxed : upwinded; // d is NaN away from the interface
    const Real clamped = std::clamp(next, -bg, bg); // computed before the select: the loop vectorises
    o[x] = nearest >= bg ? c0 : clamped;
  }
}

/// One forward-Euler pseudo-time step of block b (written to o[0..512)); `sign` and `dist`
/// are block b's 512 values from prepare_block(). Rows that are far field keep their
/// values; rows all of whose nodes lie `coarse_from` or more from the front take first-order
/// upwinding instead of S (what the front's stencils read lies closer).
template <typename Real, SpatialScheme S>
void iterate_block(const SparseGrid<Real>& grid, const Real* in, const Real* sign, const Real* dist, Real dtau,
                   Real coarse_from, std::int64_t b, Real* o) {
  alignas(64) Real tile[kTileVoxels];
  gather_tile(grid, in, b, tile);
  const Real h = Real(grid.geometry().spacing), inv_h = Real(1) / h, bg = grid.background();
  for (int z = 0; z < kBlockSize; ++z)
    for (int y = 0; y < kBlockSize; ++y) {
      const Real* row = tile + tile_index(0, y, z);
      const int i = local_index(0, y, z);
      if (row_is_far_field(row, bg)) {
        std::copy(row, row + kBlockSize, o + i);
        continue;
      }
      Real closest = bg;
      for (int x = 0; x < kBlockSize; ++x) closest = std::min(closest, std::abs(row[x]));
      if (closest >= coarse_from)
        iterate_row<Real, SpatialScheme::Upwind1>(row, sign + i, dist + i, dtau, inv_h, bg, o + i);
      else
        iterate_row<Real, S>(row, sign + i, dist + i, dtau, inv_h, bg, o + i);
    }
}

/// The blocks to reinitialise: every slot, or `listed`.
std::vector<std::int64_t> block_list(std::int64_t count, const std::vector<std::int64_t>* listed) {
  if (listed != nullptr) return *listed;
  std::vector<std::int64_t> all(static_cast<std::size_t>(count));
  for (std::int64_t b = 0; b < count; ++b) all[std::size_t(b)] = b;
  return all;
}

template <typename Real, SpatialScheme S>
void run(LevelSetT<Real>& phi, const ReinitOptions& options, int iterations) {
  SparseGrid<Real>& grid = phi.grid();
  std::vector<Real>& values = grid.values();
  const std::vector<std::int64_t> blocks = block_list(grid.block_count(), options.blocks);
  const std::int64_t nb = std::int64_t(blocks.size());
  const bool every_block = nb == grid.block_count();
  // Per listed block j (compact): phi0, the sign, the subcell distance and an Euler step.
  std::vector<Real> phi0(std::size_t(nb) * kBlockVoxels), sign(phi0.size()), dist(phi0.size()), stepped(phi0.size());
  parallel_for(0, nb, 16, [&](std::int64_t j) {
    const std::int64_t b = blocks[std::size_t(j)];
    std::copy(grid.block_values(b), grid.block_values(b) + kBlockVoxels, phi0.data() + j * kBlockVoxels);
    prepare_block(grid, values.data(), b, options.subcell_fix, options.second_order, Real(options.keep_tolerance),
                  sign.data() + j * kBlockVoxels, dist.data() + j * kBlockVoxels);
  });
  // Stage buffers over every slot: the blocks not listed keep their values and are read as
  // boundary data, so the buffers start as copies of them.
  std::vector<Real> stage1, stage2;
  if (every_block) {
    stage1.resize(values.size());
    stage2.resize(values.size());
  } else {
    stage1 = values;
    stage2 = values;
  }
  const Real dtau = Real(options.cfl * grid.geometry().spacing);
  const Real coarse_from =
      options.fine_distance > 0.0 ? Real(options.fine_distance * grid.geometry().spacing) : grid.background();
  // TVD-RK3 in pseudo-time (Shu–Osher). Forward Euler with WENO5 is unstable for this
  // Hamilton–Jacobi equation: every call roughened an exact distance function further (rms
  // of the front 1.2e-7, 4.5e-6, 9.9e-6 after 1, 4, 8 calls at h = 1/32; with TVD-RK3
  // 1.1e-7, 7.7e-7, 2.2e-6, docs/numerics.md).
  constexpr TimeScheme scheme = TimeScheme::TvdRk3;
  for (int it = 0; it < iterations; ++it) {
    check_interrupt(options.interrupter, 100.0 * it / iterations);
    const Real* in = values.data();
    for (int s = 0; s < stage_count(scheme); ++s) {
      const RkStage rk = rk_stage(scheme, s);
      Real* out = s == 1 ? stage2.data() : stage1.data(); // stage 2 reads stage1, stage 3 reads stage2
      parallel_for(0, nb, 16, [&](std::int64_t j) {
        const std::int64_t b = blocks[std::size_t(j)];
        Real* step = stepped.data() + j * kBlockVoxels;
        iterate_block<Real, S>(grid, in, sign.data() + j * kBlockVoxels, dist.data() + j * kBlockVoxels, dtau,
                               coarse_from, b, step);
        const Real* u = values.data() + b * kBlockVoxels;
        Real* o = out + b * kBlockVoxels;
        for (int k = 0; k < kBlockVoxels; ++k) o[k] = Real(rk.alpha) * u[k] + Real(rk.beta) * step[k];
      });
      in = out;
    }
    values.swap(stage1);
  }
  // Never change a sign: the caller's topology and interface position depend on it.
  const Real eps = Real(1e-3 * grid.geometry().spacing), bg = grid.background();
  const Index3 dims = grid.geometry().dims;
  parallel_for(0, nb, 16, [&](std::int64_t j) {
    const std::int64_t b = blocks[std::size_t(j)];
    Real* v = grid.block_values(b);
    const Real* v0 = phi0.data() + j * kBlockVoxels;
    for (int k = 0; k < kBlockVoxels; ++k) {
      const bool was_inside = v0[k] < Real(0);
      Real next = std::clamp(v[k], -bg, bg);
      if (was_inside != (next < Real(0))) next = was_inside ? -eps : eps;
      v[k] = v0[k] == Real(0) ? Real(0) : next;
    }
    const Index3 o = grid.block_origin(b);
    if (o.x + kBlockSize > dims.x || o.y + kBlockSize > dims.y || o.z + kBlockSize > dims.z)
      for (int z = 0; z < kBlockSize; ++z)
        for (int y = 0; y < kBlockSize; ++y)
          for (int x = 0; x < kBlockSize; ++x)
            if (o.x + x >= dims.x || o.y + y >= dims.y || o.z + z >= dims.z) v[local_index(x, y, z)] = bg;
  });
}

} // namespace

template <typename Real>
void reinitialize(LevelSetT<Real>& phi, const ReinitOptions& options) {
  if (!(options.cfl > 0.0) || options.cfl > 1.0) throw usage_error("reinitialize: cfl must be in (0, 1]");
  if (options.iterations < 0) throw usage_error("reinitialize: iterations must be >= 0");
  const int iterations =
      options.iterations > 0 ? options.iterations : int(std::ceil(2.0 * phi.half_width())) + 2;
  switch (options.scheme) {
  case SpatialScheme::Upwind1: run<Real, SpatialScheme::Upwind1>(phi, options, iterations); break;
  case SpatialScheme::Eno2: run<Real, SpatialScheme::Eno2>(phi, options, iterations); break;
  case SpatialScheme::Eno3: run<Real, SpatialScheme::Eno3>(phi, options, iterations); break;
  case SpatialScheme::Weno5: run<Real, SpatialScheme::Weno5>(phi, options, iterations); break;
  }
}

template void reinitialize<float>(LevelSetT<float>&, const ReinitOptions&);
template void reinitialize<double>(LevelSetT<double>&, const ReinitOptions&);

} // namespace levelset::numerics
