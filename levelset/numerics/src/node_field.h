#pragma once
/// @file node_field.h
/// @brief The node quantities a LevelSetSampler interpolates (NodeFieldsT): the central-
/// difference gradient and the clamped mean curvature of a node, computed the same way by
/// compute_node_fields() and by the per-query stencils. Internal to the level-set library.

#include "levelset/numerics/schemes.h"
#include "levelset/numerics/stencils.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace levelset::numerics::detail {

/// Central-difference gradient (x, y, z) and mean curvature (O-F eq. 1.8, clamped to
/// |kappa| <= 1/h) of the node at c, whose +y / +z neighbours are sy / sz values away.
/// Computed in the value type.
template <typename Real>
std::array<Real, 4> central_node_field(const Real* c, std::ptrdiff_t sy, std::ptrdiff_t sz, Real inv_h) {
  const Real i2 = Real(0.5) * inv_h, ih2 = inv_h * inv_h, i4 = Real(0.25) * ih2;
  const Real px = (c[1] - c[-1]) * i2, py = (c[sy] - c[-sy]) * i2, pz = (c[sz] - c[-sz]) * i2;
  const Real c2 = Real(2) * c[0];
  const Real pxx = (c[1] - c2 + c[-1]) * ih2, pyy = (c[sy] - c2 + c[-sy]) * ih2, pzz = (c[sz] - c2 + c[-sz]) * ih2;
  const Real pxy = (c[1 + sy] - c[1 - sy] - c[-1 + sy] + c[-1 - sy]) * i4;
  const Real pxz = (c[1 + sz] - c[1 - sz] - c[-1 + sz] + c[-1 - sz]) * i4;
  const Real pyz = (c[sy + sz] - c[sy - sz] - c[-sy + sz] + c[-sy - sz]) * i4;
  const Real kappa = mean_curvature(px, py, pz, pxx, pyy, pzz, pxy, pxz, pyz, Real(1e-20));
  return {px, py, pz, std::clamp(kappa, -inv_h, inv_h)};
}

/// Whether the nodes a tile row (starting at `row`) reads in central_node_field() all hold
/// the same clamped value: then every difference, so every field of the row, is zero.
template <typename Real>
bool uniform_far_row(const Real* row, Real bg) {
  const Real v = row[-1];
  if (!(std::abs(v) >= bg)) return false;
  int equal = 0;
  for (int b = -1; b <= 1; ++b)
    for (int a = -1; a <= 1; ++a) {
      const Real* r = row + a * kTileStrideY + b * kTileStrideZ;
      for (int x = 0; x < kBlockSize; ++x) equal += r[x] == v ? 1 : 0;
      equal += (r[-1] == v ? 1 : 0) + (r[kBlockSize] == v ? 1 : 0);
    }
  return equal == 9 * (kBlockSize + 2);
}

/// The fields of the 8 nodes of a tile row (the tile has a halo of at least 1) into out[0..8).
template <typename Real>
void node_fields_of_row(const Real* row, Real bg, Real inv_h, std::array<Real, 4>* out) {
  if (uniform_far_row(row, bg)) {
    for (int x = 0; x < kBlockSize; ++x) out[x] = {};
    return;
  }
  for (int x = 0; x < kBlockSize; ++x) out[x] = central_node_field(row + x, kTileStrideY, kTileStrideZ, inv_h);
}

} // namespace levelset::numerics::detail
