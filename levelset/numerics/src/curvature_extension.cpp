#include "curvature_extension.h"

#include "stage_output.h"

#include "levelset/base/parallel.h"
#include "levelset/numerics/schemes.h"
#include "levelset/numerics/stencils.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace levelset::numerics::detail {

namespace {

/// Nodes within this many voxels of the front get a curvature: the closest-point cell of
/// any band node has its 8 corners within sqrt(3) h of the front.
constexpr double kCurvatureReach = 1.75;

/// A node moves by the extension only where phi is a distance around it: | |grad phi| - 1 |
/// below this and all 8 corners of its closest-point cell carry a front curvature. Elsewhere
/// (the kinks of the distance function in a concave valley, where the central gradient
/// averages two directions and the closest point jumps) it takes its own curvature, as in
/// the node scheme. Without this fallback the tracked surfels in such valleys leave the
/// surface; on a sphere, which has no valley, it changes nothing.
constexpr double kDistanceTolerance = 0.3;

/// Mean curvature of the tile node at c from its 3x3x3 neighbourhood (box_curvature()).
template <typename Real>
Real tile_box_curvature(const Real* c, Real inv_h) {
  Real box[27];
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) box[neighbor_index(dx, dy, dz)] = c[dx + dy * kTileStrideY + dz * kTileStrideZ];
  return box_curvature(box, inv_h);
}

/// Mean curvature of the tile node at c by fourth-order central differences: 5-point first
/// and second derivatives, mixed ones as 5-point differences of 5-point differences. The
/// front curvature sets the front's speed directly, and the 3x3x3 box's O(h^2) bias (it
/// underestimates kappa by 1.05e-4, 3.0e-5, 1.3e-5 relative on an exact sphere at h = 1/16,
/// 1/32, 1/48) is what held the extension's order down (docs/numerics.md). Needs +-2 nodes,
/// which the half-width-5 band has within reach of the front.
template <typename Real>
double tile_fourth_order_curvature(const Real* c, double inv_h) {
  constexpr std::ptrdiff_t stride[3] = {1, kTileStrideY, kTileStrideZ};
  auto first = [](const Real* p, std::ptrdiff_t s) {
    return (8.0 * (double(p[s]) - double(p[-s])) - (double(p[2 * s]) - double(p[-2 * s]))) / 12.0;
  };
  double g[3], hess[3][3];
  for (int a = 0; a < 3; ++a) {
    const std::ptrdiff_t s = stride[a];
    g[a] = first(c, s) * inv_h;
    hess[a][a] = (-double(c[2 * s]) + 16.0 * double(c[s]) - 30.0 * double(c[0]) + 16.0 * double(c[-s]) -
                  double(c[-2 * s])) /
                 12.0 * inv_h * inv_h;
  }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) {
      const std::ptrdiff_t sa = stride[a], sb = stride[b];
      const double mixed = (8.0 * (first(c + sb, sa) - first(c - sb, sa)) - (first(c + 2 * sb, sa) - first(c - 2 * sb, sa))) /
                           12.0 * inv_h * inv_h;
      hess[a][b] = hess[b][a] = mixed;
    }
  return mean_curvature(g[0], g[1], g[2], hess[0][0], hess[1][1], hess[2][2], hess[0][1], hess[0][2], hess[1][2],
                        1e-20);
}

/// h * dphi/dx along the tile stride s: central, or one-sided where one neighbour is clamped
/// to the band's value. A clamped node no longer moves, so its value is not the distance once
/// the front has moved towards it; a central difference over it tilts the closest point, and
/// the fallback's own curvature there is wrong and spreads inward step by step.
template <typename Real>
double gradient_away_from_clamp(const Real* c, std::ptrdiff_t s, Real bg) {
  const bool minus_clamped = !(std::abs(c[-s]) < bg), plus_clamped = !(std::abs(c[s]) < bg);
  if (plus_clamped && !minus_clamped) return double(c[0] - c[-s]);
  if (minus_clamped && !plus_clamped) return double(c[s] - c[0]);
  return 0.5 * double(c[s] - c[-s]);
}

/// Pass 1: kappa at the nodes next to the front (NaN elsewhere); report[b].front_curvature.
template <typename Real>
void front_curvatures(const SparseGrid<Real>& grid, const Real* in, std::vector<Real>& kappa, SubstepReport* report) {
  const double h = grid.geometry().spacing, inv_h = 1.0 / h;
  const Real reach = Real(kCurvatureReach * h);
  kappa.assign(std::size_t(grid.block_count()) * kBlockVoxels, std::numeric_limits<Real>::quiet_NaN());
  parallel_for(0, grid.block_count(), 16, [&](std::int64_t b) {
    alignas(64) Real tile[kTileVoxels];
    gather_tile<2>(grid, in, b, tile);
    Real* k = kappa.data() + b * kBlockVoxels;
    double front = 0.0;
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x) {
          const Real* c = tile + tile_index(x, y, z);
          if (!(std::abs(c[0]) < reach)) continue;
          const double kv = std::clamp(tile_fourth_order_curvature(c, inv_h), -inv_h, inv_h);
          k[local_index(x, y, z)] = Real(kv);
          if (std::abs(double(c[0])) < h) front = std::max(front, std::abs(kv));
        }
    if (report != nullptr) report[b].front_curvature = front;
  });
}

/// kappa interpolated at index-space point q from the 8 front nodes around it; nothing if a
/// corner has no curvature (it is not next to the front, or not allocated).
template <typename Real>
std::optional<double> interpolate_front_curvature(const SparseGrid<Real>& grid, const std::vector<Real>& kappa,
                                                  const Vec3& q) {
  const Vec3 fl = glm::floor(q);
  const Index3 i0(fl);
  const Vec3 f = q - fl;
  double sum = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const std::int64_t o = grid.node_offset(i0 + Index3(dx, dy, dz));
    if (o < 0) return std::nullopt;
    const double kv = double(kappa[std::size_t(o)]);
    if (std::isnan(kv)) return std::nullopt;
    sum += (dx ? f.x : 1.0 - f.x) * (dy ? f.y : 1.0 - f.y) * (dz ? f.z : 1.0 - f.z) * kv;
  }
  return sum;
}

} // namespace

template <typename Real>
void curvature_extension_substep(const SparseGrid<Real>& grid, double b, double dt, const Real* in,
                                 const Real* phi0, double alpha, double beta, Real* out,
                                 std::vector<Real>& front_curvature, SubstepReport* report, bool last_stage,
                                 BlockBandStats* band) {
  front_curvatures(grid, in, front_curvature, report);
  const GridGeometry& g = grid.geometry();
  const double h = g.spacing;
  const Real bg = grid.background(), snap = Real(last_stage ? 1e-2 * h : 0.0), half_h = Real(0.5 * h);
  if (alpha == 0.0) phi0 = in; // not read
  parallel_for(0, grid.block_count(), 16, [&](std::int64_t blk) {
    alignas(64) Real tile[kTileVoxels];
    gather_tile<2>(grid, in, blk, tile); // +-1 for the gradient, +-2 for the thin-band check
    const Index3 origin = grid.block_origin(blk);
    const Real* p0 = phi0 + blk * kBlockVoxels;
    Real* o = out + blk * kBlockVoxels;
    constexpr std::ptrdiff_t sy = kTileStrideY, sz = kTileStrideZ;
    bool thin = false;
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x) {
          const Real* c = tile + tile_index(x, y, z);
          const int i = local_index(x, y, z);
          double rhs = 0.0;
          if (std::abs(c[0]) < bg) {
            const Vec3 grad_h(gradient_away_from_clamp(c, 1, bg), gradient_away_from_clamp(c, sy, bg),
                              gradient_away_from_clamp(c, sz, bg));
            const double g2 = glm::dot(grad_h, grad_h); // (h |grad phi|)^2
            if (g2 > 1e-12 * h * h) {
              // closest point in index space: x - (phi / h) n / |grad phi|
              const Vec3 q = Vec3(origin + Index3(x, y, z)) - (double(c[0]) / g2) * grad_h;
              const std::optional<double> kappa = interpolate_front_curvature(grid, front_curvature, q);
              if (kappa && std::abs(std::sqrt(g2) / h - 1.0) < kDistanceTolerance) {
                rhs = b * *kappa;
              } else {
                // the closest point is not to be trusted: the node scheme's own curvature
                rhs = b * double(tile_box_curvature(c, Real(1.0 / h))) * std::sqrt(g2) / h;
              }
            }
            if (std::abs(c[0]) < half_h)
              thin = thin || !(std::abs(c[2]) < bg) || !(std::abs(c[-2]) < bg) || !(std::abs(c[2 * sy]) < bg) ||
                     !(std::abs(c[-2 * sy]) < bg) || !(std::abs(c[2 * sz]) < bg) || !(std::abs(c[-2 * sz]) < bg);
          }
          const Real stepped = Real(double(c[0]) + dt * rhs);
          const Real combined = alpha == 0.0 ? stepped : Real(alpha) * p0[i] + Real(beta) * stepped;
          const Real clamped = std::clamp(combined, -bg, bg);
          o[i] = std::abs(clamped) > bg - snap ? std::copysign(bg, clamped) : clamped;
        }
    finish_stage_block(grid, blk, p0, o, report, band);
    if (report != nullptr) report[blk].thin = thin;
  });
}

template void curvature_extension_substep<float>(const SparseGrid<float>&, double, double, const float*, const float*,
                                                 double, double, float*, std::vector<float>&, SubstepReport*, bool,
                                                 BlockBandStats*);
template void curvature_extension_substep<double>(const SparseGrid<double>&, double, double, const double*,
                                                  const double*, double, double, double*, std::vector<double>&,
                                                  SubstepReport*, bool, BlockBandStats*);

} // namespace levelset::numerics::detail
