#pragma once
/// @file diagnostics.h
/// @brief Measurements on a level set, for tests, benchmarks and the GUI: zero-crossing
/// points, radius statistics, enclosed volume, |grad phi| error, interface curvature,
/// and a validity check (empty string when valid).

#include "levelset/numerics/level_set.h"

#include <string>
#include <vector>

namespace levelset::numerics {

/// Points where phi changes sign along grid edges (root of the cubic through the four
/// nodes along the edge when they are all in the band, else linear), one per sign-changing edge, in world coordinates. Sorted by block slot then node.
template <typename Real>
[[nodiscard]] std::vector<Vec3> zero_crossings(const LevelSetT<Real>& phi);

struct RadiusStats {
  double mean = 0.0, min = 0.0, max = 0.0, rms_deviation = 0.0;
  std::size_t count = 0;
};
/// Distance statistics of points from `center`.
[[nodiscard]] RadiusStats radius_stats(const std::vector<Vec3>& points, const Vec3& center);

/// Enclosed volume (3D): sum of a smoothed Heaviside H(-phi) (width 1.5 h) times h^3 over
/// allocated nodes, plus the inside far-field blocks.
template <typename Real>
[[nodiscard]] double enclosed_volume(const LevelSetT<Real>& phi);

struct GradientError {
  double max_error = 0.0;  ///< max | |grad phi| - 1 |
  double mean_error = 0.0; ///< mean | |grad phi| - 1 |
  std::size_t count = 0;
};
/// | |grad phi| - 1 | with central differences over nodes with |phi| < `within` (world units)
/// whose 6 neighbours are all in the band.
template <typename Real>
[[nodiscard]] GradientError gradient_error(const LevelSetT<Real>& phi, double within);

/// Minimum and maximum mean curvature sampled at the zero crossings.
template <typename Real>
void interface_curvature_range(const LevelSetT<Real>& phi, double& min_kappa, double& max_kappa);

/// Validity check: empty when valid, else what failed: non-finite values, |phi| beyond the
/// band, unallocated neighbours of opposite sign to the band's edge, an empty level set.
template <typename Real>
[[nodiscard]] std::string check_level_set(const LevelSetT<Real>& phi);

} // namespace levelset::numerics
