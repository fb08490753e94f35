#pragma once
// Private helpers of the sphere map: the orientation of a spherical triangle, the "mapped" test
// of a direction, and the rotation of a graph embedding onto the model's radial directions.
#include "levelset/base/vec.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <vector>

namespace levelset::spheremap::detail {

/// Orientation of the spherical triangle (a, b, c) of unit vectors: > 0 counter-clockwise seen
/// from outside. Written with edge vectors: the triple product a . (b x c) is the same number,
/// but for directions 1e-10 apart (a limb crowded by a conformal-like map) its cross product
/// is all rounding.
inline double spherical_orientation(const Vec3& a, const Vec3& b, const Vec3& c) {
  return glm::dot(glm::cross(b - a, c - a), a + b + c);
}

/// A surfel is mapped when its sphere direction is finite and unit.
inline bool valid_direction(const Vec3& d) {
  const double l = glm::length(d);
  return std::isfinite(l) && std::abs(l - 1.0) < 1e-3;
}

/// Rotates the directions d (a proper rotation, Kabsch) to match the radial directions
/// normalize(x - center) of the positions best in the least-squares sense, so the user's pole
/// axis and phi = 0 direction keep their place on the model. Defined in tutte_embedding.cpp.
void align_with_model(std::vector<Vec3>& d, const std::vector<Vec3>& positions, const Vec3& center);

} // namespace levelset::spheremap::detail
