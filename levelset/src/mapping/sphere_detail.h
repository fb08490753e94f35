#pragma once
// Private helpers of the mapping code (quality.cpp, repair.cpp): tangent frames, the
// "mapped" test of a sphere direction, and a blocked parallel loop over the surfels with
// progress / cancellation between blocks.
#include "levelset/numerics/grid_geometry.h"
#include "levelset/base/interrupter.h"
#include "levelset/base/parallel.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace levelset::mapping::detail {

/// Any unit vector orthogonal to the unit vector n.
inline Vec3 orthogonal(const Vec3& n) {
  const Vec3 a = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  return glm::normalize(glm::cross(n, a));
}

/// Orientation of the spherical triangle (a, b, c) of unit vectors: > 0 counter-clockwise seen
/// from outside. Written with edge vectors: the triple product a . (b x c) is the same number,
/// but for directions 1e-10 apart (a limb crowded by a conformal-like map) its cross product
/// is all rounding (camel's Tutte map: 2025 of 18172 graph triangles "folded" that way, 52 here).
inline double spherical_orientation(const Vec3& a, const Vec3& b, const Vec3& c) {
  return glm::dot(glm::cross(b - a, c - a), a + b + c);
}

/// Surfels whose normals are more than 120 degrees apart are on the two sides of a thin part
/// (an ear, a fin), never neighbours on the surface however close.
inline bool facing_apart(const Vec3& normal_a, const Vec3& normal_b) { return glm::dot(normal_a, normal_b) < -0.5; }

/// On a smooth surface the chord between two surfels is perpendicular to their mean normal
/// (exactly on a sphere or a cylinder). A chord steeper than 64 degrees to that plane joins a
/// sheet to another in front of or behind it (camel's ear before its head, 0.001 thick, whose
/// surfels were the nearest to the head's), however close they are. Every edge of the ten
/// shared models' meshes is below the bound (the steepest 0.89, a step of phobos').
inline bool other_sheet(const Vec3& position_a, const Vec3& normal_a, const Vec3& position_b, const Vec3& normal_b) {
  constexpr double kMaxSine = 0.9;
  const Vec3 chord = position_b - position_a, mean = normal_a + normal_b;
  return std::abs(glm::dot(mean, chord)) > kMaxSine * glm::length(mean) * glm::length(chord);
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

/// fn(i) for i in [0, n), in parallel, in blocks with a progress / cancellation check before each.
template <typename Fn>
void for_each_surfel(std::size_t n, Interrupter* interrupter, Fn&& fn) {
  const std::int64_t block = 16384;
  for (std::int64_t begin = 0; begin < std::int64_t(n); begin += block) {
    check_interrupt(interrupter, 100.0 * double(begin) / double(n));
    const std::int64_t end = std::min<std::int64_t>(std::int64_t(n), begin + block);
    parallel_for(begin, end, 256, [&](std::int64_t i) { fn(std::size_t(i)); });
  }
}

} // namespace levelset::mapping::detail
