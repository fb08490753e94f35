#pragma once
/// @file reinitialize.h
/// @brief Reinitialisation: restores |grad phi| = 1 in the band without moving the zero
/// level set, by iterating the PDE  phi_tau + S(phi0) (|grad phi| - 1) = 0  to steady state
/// (Sussman–Smereka–Osher) with Godunov upwinding, TVD-RK3 pseudo-time steps of cfl x h,
/// and the Russo–Smereka subcell fix: nodes next to the interface are driven towards the
/// distance D = phi0 / |grad phi0| estimated from phi0 itself, so the interface stays where
/// phi0 put it.

#include "levelset/numerics/level_set.h"
#include "levelset/numerics/schemes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace levelset::numerics {

struct ReinitOptions {
  int iterations = 0;     ///< pseudo-time steps; 0 = auto (ceil(2 x half-width) + 2)
  double cfl = 0.5;       ///< d tau = cfl * h
  bool subcell_fix = true; ///< Russo–Smereka fix; false = plain smoothed-sign PDE (S = phi0 / sqrt(phi0^2 + h^2))
  /// Subcell distance to higher order: |grad phi0| by fourth-order central differences and
  /// the zero of phi0 along the normal line from the quadratic phi0 + t|g| + t^2 (n.H.n)/2
  /// (H the central-difference Hessian). A distance function is then a fixed point to
  /// O((h/R)^4) (20 calls on an exact sphere, R = 64 h: drift 8.6e-8 R against 1.6e-7 R), but
  /// under curvature flow the error per call is dominated by something else
  /// (docs/numerics.md), so it is off by default. false = Russo–Smereka's D = phi0 / |grad phi0|
  /// with second-order central differences.
  bool second_order = false;
  /// Near-interface nodes whose |grad phi0| is within this of 1 keep phi0 as their distance
  /// (0 = always use Russo–Smereka's phi0 / |grad phi0|, the default: measured to be more
  /// accurate under curvature flow, docs/numerics.md).
  double keep_tolerance = 0.0;
  /// One-sided derivatives in the Godunov Hamiltonian. WENO5 by default: the curvature term
  /// takes second differences of the reinitialised values, so their local error must be
  /// O(h^4) or better for a second-order interface (ENO2 gave first order, docs/numerics.md).
  SpatialScheme scheme = SpatialScheme::Weno5;
  /// Rows of 8 nodes that all lie this many voxels or more from the front take first-order
  /// upwinding instead of `scheme` (0, the default: `scheme` everywhere). With 2 a call costs
  /// 12 % less on the h = 1/64 sphere, and curvature flow there ends 9 % (on demand) to 23 %
  /// (every 5 steps) further off the exact radius (docs/numerics.md): the front's stencils
  /// read the upwinded layers, so the default keeps WENO5 throughout.
  double fine_distance = 0.0;
  /// The slots to reinitialise, in increasing order (null: every block). The other blocks
  /// keep their values; those next to a listed block are its boundary data.
  const std::vector<std::int64_t>* blocks = nullptr;
  Interrupter* interrupter = nullptr;
};

/// Reinitialises `phi` in place (every allocated block). Never changes the sign of a node.
template <typename Real>
void reinitialize(LevelSetT<Real>& phi, const ReinitOptions& options = {});

/// Pseudo-time iterations of a periodic reinitialisation (every N steps) of a band of
/// `half_width` voxels, 2D or 3D: the field is still nearly a distance, so 4, or the
/// half-width + 1 if fewer: as accurate as more iterations there (docs/numerics.md), fewer lose
/// order. A call on demand repairs a drifted band and sweeps it all.
[[nodiscard]] inline int periodic_reinit_iterations(double half_width) {
  return std::min(int(std::ceil(half_width)) + 1, 4);
}

extern template void reinitialize<float>(LevelSetT<float>&, const ReinitOptions&);
extern template void reinitialize<double>(LevelSetT<double>&, const ReinitOptions&);

} // namespace levelset::numerics
