#pragma once
/// @file curvature_extension.h
/// @brief Mean curvature flow by velocity extension (Adalsteinsson & Sethian 1999, "The
/// fast construction of extension velocities in level set methods"): every band node moves
/// with the mean curvature of the *front* at its closest point, phi_t = b kappa(cp(x)).
///
/// The curvature is computed by central differences only at the nodes next to the front
/// (|phi| < 1.75 h, whose 3x3x3 stencils stay inside a band of half-width 4), and carried to
/// every band node by trilinear interpolation at its closest point estimate
/// cp(x) = x - phi grad(phi) / |grad phi|^2. The speed is then constant along the normals,
/// so a distance function stays one and the clamp at the band's edge never enters a
/// curvature stencil: the direct scheme's band-edge error (docs/numerics.md) is gone.
/// Where phi is not a distance around a node (a kink of the distance function in a concave
/// valley) the node falls back to its own curvature (kDistanceTolerance in the .cpp).
/// Internal to the evolution (EvolutionOptions::curvature_speed).

#include "levelset/numerics/evolution.h"

#include <vector>

namespace levelset::numerics::detail {

/// Band half-width from which CurvatureSpeed::Auto picks the extension: 5 lets the front
/// move about 1.8 voxels between reinitialisations before the stencils read the clamp.
inline constexpr double kExtensionAutoHalfWidth = 5.0;

/// One Euler substep out = alpha * phi0 + beta * (in + dt * b * kappa(cp)) of the extension
/// scheme over every block (alpha = 0: out = in + dt * ...), clamped to the band; fills
/// report[b] like euler_substep. `front_curvature` is scratch (resized here).
/// last_stage: snap values within 1e-2 h of the band edge to it. `band`: as in euler_substep.
template <typename Real>
void curvature_extension_substep(const SparseGrid<Real>& grid, double b, double dt, const Real* in,
                                 const Real* phi0, double alpha, double beta, Real* out,
                                 std::vector<Real>& front_curvature, SubstepReport* report, bool last_stage,
                                 BlockBandStats* band);

} // namespace levelset::numerics::detail
