#pragma once
/// @file harmonic_projection.h
/// @brief Second evolution by the streamlines of a harmonic field: one-to-one for any closed
/// genus-0 surface, not only for star-shaped or convex ones.
///
/// Between the surface S (the zero level set of the surfels' SDF) and a concentric outer sphere
/// of radius R_out about the centre c, solve Laplace's equation
///     Δu = 0,   u = 0 on S,   u = 1 on |x - c| = R_out,
/// and carry every surfel along the field line of ∇u from S out to the sphere. Field lines of
/// a smooth field never cross, and u grows strictly along each, so distinct surfels end at
/// distinct points of the sphere, with their cyclic order kept (the argument of Laplace-based
/// cortical thickness, Jones, Buchbinder, Aharon 2000, "Three-dimensional mapping of cortical
/// thickness using Laplace's equation"). Deep concavities are compressed, thin protrusions
/// spread, but nothing folds as long as the grid resolves the gaps outside the surface.
///
/// Discretisation: node-centred uniform grid over the outer sphere's bounding cube, 7-point
/// Laplacian, both boundaries placed at their subcell crossing on each grid edge (the
/// symmetric second-order Dirichlet treatment of Gibou, Fedkiw, Cheng, Kang 2002, "A
/// second-order-accurate symmetric discretization of the Poisson equation on irregular
/// domains"), solved by conjugate gradients with a Jacobi preconditioner, matrix-free. Past
/// each boundary u is extended linearly along the distance (u ≈ φ ∂u/∂n), so the node
/// gradients (central differences) and their trilinear interpolation, the traced field, are
/// smooth across S. Field lines are integrated with RK4 in arc length.

#include "levelset/numerics/grid_geometry.h"
#include "levelset/base/interrupter.h"

#include <cstddef>
#include <vector>

namespace levelset::spheremap {

struct HarmonicOptions {
  static constexpr int kMaxResolution = 512; ///< bounds the dense grid's memory (about 9 GB there)
  int resolution = 128;            ///< grid cells across the outer sphere's diameter, 8 to kMaxResolution
  double outer_radius_scale = 1.5; ///< R_out / (largest distance of a surfel from the centre)
  double tolerance = 1e-10;        ///< conjugate gradients: stop at |r| <= tolerance |b|
  int max_iterations = 20000;
  double step_voxels = 0.5;        ///< field-line integration step, in voxels of arc length
};

struct HarmonicStats {
  numerics::GridGeometry grid;
  std::size_t unknowns = 0;      ///< grid nodes between the surface and the outer sphere
  int iterations = 0;            ///< conjugate-gradient iterations
  double relative_residual = 0.0;
  std::size_t stalled = 0;       ///< surfels whose field line did not reach the sphere (radial fallback)
  double seconds_sdf = 0.0;
  double seconds_solve = 0.0;
  double seconds_trace = 0.0;
};

/// Unit sphere directions (about `center`) of the surfels, by the field lines of the harmonic
/// field between their surface and the outer sphere.
/// @param positions, normals, radii  the surfels (the surface is their SDF, surfel_sdf.h)
/// @throw Error (Usage) on empty or mismatched input or bad options,
///        (Internal) if the solver does not converge, levelset::Cancelled on cancellation
[[nodiscard]] std::vector<Vec3> harmonic_directions(const std::vector<Vec3>& positions,
                                                    const std::vector<Vec3>& normals,
                                                    const std::vector<double>& radii, const Vec3& center,
                                                    const HarmonicOptions& options = {},
                                                    Interrupter* interrupter = nullptr,
                                                    HarmonicStats* stats = nullptr);

} // namespace levelset::spheremap
