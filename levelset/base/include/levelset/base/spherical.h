#pragma once
/// @file spherical.h
/// @brief Spherical coordinates of a direction about two orthonormal axes: theta in [0, pi]
/// from `pole`, phi in [0, 2 pi) from `zero`, counter-clockwise about `pole`. The one
/// definition behind the parameter sphere's frame and the angles an SFL file stores.

#include "levelset/base/vec.h"


namespace levelset {

/// (theta, phi) of `direction` (need not be unit). @param pole, zero unit and orthogonal.
[[nodiscard]] Vec2 spherical_angles(const Vec3& direction, const Vec3& pole, const Vec3& zero);
/// The unit direction of (theta, phi): the inverse of spherical_angles().
[[nodiscard]] Vec3 spherical_direction(const Vec2& theta_phi, const Vec3& pole, const Vec3& zero);

} // namespace levelset
