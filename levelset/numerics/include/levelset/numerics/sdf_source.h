#pragma once
/// @file sdf_source.h
/// @brief Where the initial signed distance function comes from.
///
/// The narrow-band level set activates the grid blocks around `seed_points()`, asks
/// `signed_distance()` for every node of those blocks, and sets the sign of all other
/// regions by flood fill from the domain boundary (which is outside). Analytic shapes
/// (sphere, torus, box) implement this for tests; SurfelSdf implements it from oriented surfels.

#include "levelset/numerics/grid_geometry.h"

#include <vector>

namespace levelset::numerics {

class SdfSource {
public:
  virtual ~SdfSource() = default;
  /// Points on (or within half a voxel of) the surface; blocks near them are activated.
  [[nodiscard]] virtual const std::vector<Vec3>& seed_points() const = 0;
  /// Signed Euclidean distance to the surface, negative inside. Must be valid (a true
  /// distance with the right sign) at least within the narrow band around the surface.
  /// Thread-safe: called from many threads at once.
  [[nodiscard]] virtual double signed_distance(const Vec3& p) const = 0;
};

} // namespace levelset::numerics
