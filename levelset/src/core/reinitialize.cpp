#include "levelset/reinitialize.h"

#include "levelset/parallel.h"
#include "levelset/stencils.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace levelset {

namespace {

/// Per-node data of phi0: the sign used in the PDE and, for nodes next to the interface,
/// the Russo–Smereka distance estimate D = phi0 / |grad phi0| (NaN elsewhere).
template <typename Real>
void prepare_block(const SparseGrid<Real>& grid, const Real* phi0, std::int64_t b, bool subcell_fix,
                   Real keep_tolerance, Real* sign, Real* dist) {
  alignas(64) Real tile[kTileVoxels];
  gather_tile<1>(grid, phi0, b, tile); // reads +-1 node only
  const Real h = Real(grid.geometry().spacing);
  const std::ptrdiff_t strides[3] = {1, kTileStrideY, kTileStrideZ};
  const bool central_gradient = true;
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
        Real g2 = Real(0);
        for (const std::ptrdiff_t st : strides) {
          const Real m = c[-st], q = c[st];
          if (m * p < Real(0) || q * p < Real(0)) near = true;
          const Real a = central_gradient ? (q - m) * Real(0.5)
                                          : std::max({std::abs(q - m) * Real(0.5), std::abs(q - p), std::abs(p - m)});
          g2 += a * a;
        }
        if (near) {
          const Real grad = std::sqrt(g2) / h;
          // phi0 already a distance to within the tolerance: it is the better estimate
          d[i] = std::abs(grad - Real(1)) <= keep_tolerance ? p : p / std::max(grad, Real(1e-6));
        }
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
  std::vector<Real> sign(values.size()), dist(values.size()), other(values.size());
  const std::int64_t n = grid.block_count();
  parallel_for(0, n, 16, [&](std::int64_t b) {
    prepare_block(grid, phi0.data(), b, options.subcell_fix, Real(options.keep_tolerance), sign.data(), dist.data());
  });
  const Real dtau = Real(options.cfl * grid.geometry().spacing);
  for (int it = 0; it < iterations; ++it) {
    check_interrupt(options.interrupter, 100.0 * it / iterations);
    parallel_for(0, n, 16, [&](std::int64_t b) {
      iterate_block<Real, S>(grid, values.data(), sign.data(), dist.data(), dtau, b, other.data());
    });
    values.swap(other);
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
  if (!(options.cfl > 0.0) || options.cfl > 1.0) throw std::invalid_argument("reinitialize: cfl must be in (0, 1]");
  if (options.iterations < 0) throw std::invalid_argument("reinitialize: iterations must be >= 0");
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

} // namespace levelset
