#pragma once
/// @file grid_geometry.h
/// @brief Geometry of a uniform, node-centred Cartesian grid: origin, spacing, node counts.
///
/// Convention: node (i, j, k) sits at world position origin + h * (i, j, k); i runs
/// fastest in linear order. Values live on nodes (vertex-centred, as in ToolboxLS and
/// the Osher–Fedkiw book), not on cell centres.

#include "levelset/base/vec.h"

#include <glm/vec3.hpp>

#include <cstdint>

namespace levelset::numerics {

using Index3 = glm::ivec3; ///< index-space node coordinate

/// Uniform grid geometry shared by every 3D field, sampler and tracker.
struct GridGeometry {
  Vec3 origin{0.0};    ///< world position of node (0, 0, 0)
  double spacing = 1.0; ///< h, the same along every axis
  Index3 dims{0};      ///< node counts along x, y, z

  [[nodiscard]] Vec3 node_to_world(const Index3& ijk) const { return origin + spacing * Vec3(ijk); }
  /// Continuous index-space coordinate of a world point (node (i,j,k) -> (i,j,k)).
  [[nodiscard]] Vec3 world_to_index(const Vec3& p) const { return (p - origin) / spacing; }
  [[nodiscard]] bool contains(const Index3& ijk) const {
    return ijk.x >= 0 && ijk.y >= 0 && ijk.z >= 0 && ijk.x < dims.x && ijk.y < dims.y && ijk.z < dims.z;
  }
  [[nodiscard]] std::int64_t node_count() const {
    return std::int64_t(dims.x) * std::int64_t(dims.y) * std::int64_t(dims.z);
  }
  [[nodiscard]] Vec3 max_corner() const { return node_to_world(dims - Index3(1)); }
};

} // namespace levelset::numerics
