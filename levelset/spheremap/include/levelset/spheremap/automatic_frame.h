#pragma once
/// @file automatic_frame.h
/// @brief The default frame of the parameter sphere: where the poles and the seam fall.
///
/// The frame only rotates the spherical coordinates; it never changes a surfel's direction, so
/// whether the map is one-to-one does not depend on it, only where the two poles (where theta
/// crowds the texture) and the seam (phi = 0, where the texture wraps) land on the model.
///  - Pole axis: the model's longest principal axis (PCA of the surfel positions, each weighted
///    by its splat area r^2 where radii are known), its largest component made positive (the
///    first of equal ones). A model whose longest axis is not clearly longer than the next
///    (eigenvalue ratio below kPoleAxisTie: a sphere, a cube, a disc) keeps +Z.
///  - phi = 0: towards -Z (the side the "front" view, from +Z, does not see) orthogonal to the
///    pole; for a pole within acos(kPoleNearZ) of the Z axis, where every meridian faces the
///    front view alike, towards +X orthogonal to the pole (so +Z pole, +X zero stays the layout
///    of round models).

#include "levelset/base/vec.h"

#include <span>

namespace levelset::spheremap {

/// Largest over second-largest eigenvalue of the covariance below which the longest principal
/// axis counts as undetermined (extents within about 5 %).
inline constexpr double kPoleAxisTie = 1.1;
/// |pole . Z| above which the pole counts as along the view axis (within about 26 degrees).
inline constexpr double kPoleNearZ = 0.9;

/// The automatic pole axis of a model (unit).
/// @param radii  #S splat radii as weights r^2, or empty for equal weights
/// @throw Error (Usage) if there are no positions or the radii's size differs
[[nodiscard]] Vec3 automatic_pole(std::span<const Vec3> positions, std::span<const double> radii = {});

/// The automatic phi = 0 direction for a pole axis (unit, orthogonal to `pole`).
/// @throw Error (Usage) if the pole is zero or not finite
[[nodiscard]] Vec3 automatic_zero(const Vec3& pole);

} // namespace levelset::spheremap
