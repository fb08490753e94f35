#pragma once
/// @file trilinear.h
/// @brief Trilinear interpolation of node values at a continuous index-space position, the
/// one every grid sampler uses (level_set.h's sampler, the harmonic projection's field).

#include "levelset/numerics/grid_geometry.h"

#include <glm/common.hpp>

namespace levelset::numerics {

/// Trilinear interpolation of node_fn(Index3) at index-space position q (node (i, j, k) at
/// q = (i, j, k)). Corners of weight zero are not read, so q may lie on the grid's upper face.
template <typename T, typename NodeFn>
T trilinear(const Vec3& q, NodeFn&& node_fn) {
  const Vec3 fl = glm::floor(q);
  const Index3 i0(fl);
  const Vec3 f = q - fl;
  T result{};
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? f.x : 1.0 - f.x) * (dy ? f.y : 1.0 - f.y) * (dz ? f.z : 1.0 - f.z);
    if (w == 0.0) continue;
    result += T(node_fn(i0 + Index3(dx, dy, dz)) * w);
  }
  return result;
}

} // namespace levelset::numerics
