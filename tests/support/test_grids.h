#pragma once
// Grids shared by the level-set tests.
#include "levelset/numerics/grid_geometry.h"

#include <cmath>

namespace levelset::test {

/// Cube [-extent, extent]^3 with spacing h, node 0 at the corner.
inline numerics::GridGeometry centred_grid(double h, double extent) {
  numerics::GridGeometry g;
  g.spacing = h;
  g.origin = Vec3(-extent);
  g.dims = numerics::Index3(int(std::lround(2 * extent / h)) + 1);
  return g;
}

} // namespace levelset::test
