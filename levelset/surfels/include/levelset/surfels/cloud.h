#pragma once
/// @file cloud.h
/// @brief The surfels of a model as flat arrays in world coordinates: the one type every
/// stage, the tools and the viewer pass around.

#include "levelset/base/vec.h"

#include <cstddef>
#include <span>
#include <vector>

namespace levelset::surfels {

/// #S surfels, in the model's order.
struct SurfelCloud {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  ///< unit, outward
  std::vector<double> radii;  ///< splat radii, > 0 once complete_radii() ran
  std::vector<Vec3> colours;  ///< sRGB in [0, 1], or empty

  [[nodiscard]] std::size_t size() const { return positions.size(); }
  [[nodiscard]] bool empty() const { return positions.empty(); }
  /// @throw Error (BadInput) unless normals and radii have size() entries and colours none or size().
  void validate() const;
};

/// 0.8 x the distance to the k-th nearest other surfel, for every surfel (a splat that
/// overlaps its neighbours'); 1 for a cloud of one surfel.
[[nodiscard]] std::vector<double> estimate_radii(std::span<const Vec3> positions, int k = 8);

/// The one radius policy of every reader: a surfel whose radius is missing (radii shorter
/// than positions) or not > 0 gets estimate_radii()'s; where that is 0 too (surfels on one
/// spot), the smallest positive radius of the cloud (1 if there is none).
void complete_radii(SurfelCloud& cloud);

} // namespace levelset::surfels
