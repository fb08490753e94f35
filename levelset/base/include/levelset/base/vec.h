#pragma once
/// @file vec.h
/// @brief The vector types every module shares: world-space points and vectors, and 2D points
/// (texture coordinates, sphere angles), in double precision (GLM).

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cmath>

namespace levelset {

using Vec3 = glm::dvec3; ///< world-space point or vector
using Vec2 = glm::dvec2; ///< a point of a 2D domain: texture coordinates, sphere angles

/// Any unit vector orthogonal to the unit vector n.
inline Vec3 orthogonal(const Vec3& n) {
  const Vec3 a = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  return glm::normalize(glm::cross(n, a));
}

} // namespace levelset
