#pragma once
// Private to the surfel graph (fans.cpp, surfel_graph.cpp): when two close surfels are not
// neighbours on the surface.
#include "levelset/base/vec.h"

#include <glm/geometric.hpp>

#include <cmath>

namespace levelset::surfelgraph::detail {

/// Surfels whose normals are more than 120 degrees apart are on the two sides of a thin part
/// (an ear, a fin), never neighbours on the surface however close.
inline bool facing_apart(const Vec3& normal_a, const Vec3& normal_b) { return glm::dot(normal_a, normal_b) < -0.5; }

/// On a smooth surface the chord between two surfels is perpendicular to their mean normal
/// (exactly on a sphere or a cylinder). A chord steeper than 64 degrees to that plane joins a
/// sheet to another in front of or behind it (a thin ear before a head), however close they
/// are; a surface's own edges stay well below that bound.
inline bool other_sheet(const Vec3& position_a, const Vec3& normal_a, const Vec3& position_b, const Vec3& normal_b) {
  constexpr double kMaxSine = 0.9;
  const Vec3 chord = position_b - position_a, mean = normal_a + normal_b;
  return std::abs(glm::dot(mean, chord)) > kMaxSine * glm::length(mean) * glm::length(chord);
}

} // namespace levelset::surfelgraph::detail
