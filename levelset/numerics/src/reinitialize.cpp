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

/// Per-node data of phi0: the sign used in the PDE and, for nodes next to the interface,
/// the Russo–Smereka distance estimate D = phi0 / |grad phi0| (NaN elsewhere).
template <typename Real>
void prepare_block(const SparseGrid<Real>& grid, const Real* phi0, std::int64_t b, bool subcell_fix,
                   bool second_order, Real keep_tolerance, Real* sign, Real* dist) {
  alignas(64) Real tile[kTileVoxels];
  gather_tile<2>(grid, phi0, b, tile); // reads +-2 nodes (fourth-order gradient)
  const Real h = Real(grid.geometry().spacing), bg = grid.background();
  const std::ptrdiff_t strides[3] = {1, kTileStrideY, kTileStrideZ};
  Real* s = sign + b * kBlockVoxels;
  Real* d = dist + b * kBlockVoxels;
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

template <typename Real, SpatialScheme S>
void iterate_block(const SparseGrid<Real>& grid, const Real* in, const Real* sign, const Real* dist, Real dtau,
                   std::int64_t b, Real* out) {
  alignas(64) Real tile[kTileVoxels];
  gather_tile(grid, in, b, tile);
  const Real h = Real(grid.geometry().spacing), inv_h = Real(1) / h, bg = grid.background();
  const Real* s = sign + b * kBlockVoxels;
  const Real* d = dist + b * kBlockVoxels;
  Real* o = out + b * kBlockVoxels;
  const std::ptrdiff_t strides[3] = {1, kTileStrideY, kTileStrideZ};
  for (int z = 0; z < kBlockSize; ++z)
    for (int y = 0; y < kBlockSize; ++y)
      for (int x = 0; x < kBlockSize; ++x) {
        const Real* c = tile + tile_index(x, y, z);
        const int i = local_index(x, y, z);
        // Far field (the node and its 6 neighbours clamped): its distance is >= the band, keep it.
        if (!(std::abs(c[0]) < bg) && !(std::abs(c[1]) < bg) && !(std::abs(c[-1]) < bg) &&
            !(std::abs(c[kTileStrideY]) < bg) && !(std::abs(c[-kTileStrideY]) < bg) &&
            !(std::abs(c[kTileStrideZ]) < bg) && !(std::abs(c[-kTileStrideZ]) < bg)) {
          o[i] = c[0];
          continue;
        }
        Real next;
        if (!std::isnan(d[i])) {
          // subcell fix: relax towards the distance estimated from phi0
          next = c[0] - dtau * inv_h * (s[i] * std::abs(c[0]) - d[i]);
        } else {
          Real g2 = Real(0);
          for (const std::ptrdiff_t st : strides) {
            Real v[7], dm, dp;
            for (int k = 0; k < 7; ++k) v[k] = c[(k - 3) * st];
            one_sided_derivatives<S>(v, inv_h, dm, dp);
            g2 += godunov_axis_sqr(s[i] > Real(0), dm, dp);
          }
          next = c[0] - dtau * s[i] * (std::sqrt(g2) - Real(1));
        }
        o[i] = std::clamp(next, -bg, bg);
      }
}

template <typename Real, SpatialScheme S>
void run(LevelSetT<Real>& phi, const ReinitOptions& options, int iterations) {
  SparseGrid<Real>& grid = phi.grid();
  std::vector<Real>& values = grid.values();
  const std::vector<Real> phi0 = values;
  std::vector<Real> sign(values.size()), dist(values.size()), stage1(values.size()), stage2(values.size()),
      stepped(values.size());
  const std::int64_t n = grid.block_count();
  parallel_for(0, n, 16, [&](std::int64_t b) {
    prepare_block(grid, phi0.data(), b, options.subcell_fix, options.second_order, Real(options.keep_tolerance), sign.data(), dist.data());
  });
  const Real dtau = Real(options.cfl * grid.geometry().spacing);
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
      parallel_for(0, n, 16, [&](std::int64_t b) {
        iterate_block<Real, S>(grid, in, sign.data(), dist.data(), dtau, b, stepped.data());
        const std::size_t first = std::size_t(b) * kBlockVoxels;
        for (std::size_t k = first; k < first + kBlockVoxels; ++k)
          out[k] = Real(rk.alpha) * values[k] + Real(rk.beta) * stepped[k];
      });
      in = out;
    }
    values.swap(stage1);
  }
  // Never change a sign: the caller's topology and interface position depend on it.
  const Real eps = Real(1e-3 * grid.geometry().spacing);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const bool was_inside = phi0[i] < Real(0);
    if (was_inside != (values[i] < Real(0))) values[i] = was_inside ? -eps : eps;
    if (phi0[i] == Real(0)) values[i] = Real(0);
  }
  phi.clamp_values();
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
