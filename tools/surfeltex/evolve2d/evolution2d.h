#pragma once
/// @file evolution2d.h
/// @brief The 2D mode of `surfeltex evolve2d`, a demonstration of the level-set numerics:
/// evolution of phi on a Grid2 with the same kernels as the 3D Evolution:
///   phi_t + V.grad(phi) + (a - b kappa) |grad phi| = 0,
/// accuracy levels, CFL rule (2D: parabolic dt <= cfl h^2 / (2 d b) with d = 2),
/// Russo–Smereka reinitialisation, a narrow band (only nodes within the band are updated)
/// and optional topology preservation with 2D simple points (8/4 connectivity).

#include "levelset/numerics/evolution.h"
#include "evolve2d/grid2.h"

#include <cstdint>
#include <functional>
#include <limits>

namespace surfeltex::evolve2d {

using levelset::Interrupter;
using levelset::numerics::Accuracy;
using levelset::numerics::SpatialScheme;

using VelocityField2 = std::function<Vec2(const Vec2& position, double time)>;

struct Motion2 {
  VelocityField2 velocity;            ///< convection; empty = none
  double normal_speed = 0.0;          ///< a
  double curvature_coefficient = 0.0; ///< b >= 0 (speed -b kappa)
};

struct Evolution2DOptions {
  Motion2 motion;
  Accuracy accuracy = Accuracy::High;
  double cfl = 0.5;
  int reinit_every = 5;          ///< 0 = only when the front may have moved reinit_distance voxels
  /// Also reinitialise after the front may have moved this many voxels (bound: elapsed time
  /// x (max |V|_1 + |a| + b max|kappa| over the nodes within a voxel of the front)).
  double reinit_distance = 1.0;
  int reinit_iterations = 0;     ///< 0 = auto
  /// Band half-width in voxels; |phi| is clamped to it. The clamp's corner feeds an error
  /// into the curvature stencils that creeps one node per step towards the front, so the
  /// band must be wider than the steps between reinitialisations: with 4 the circle's
  /// curvature flow did not converge (orders 1.69, 0.77, -0.37 from 33 to 257 nodes), with
  /// 8 it converges at 2.00 (docs/numerics.md).
  double half_width = 8.0;
  bool preserve_topology = false;
  double max_dt = std::numeric_limits<double>::infinity();
  Interrupter* interrupter = nullptr;
};

/// True iff the centre of a 3x3 binary neighbourhood (bit (dy+1)*3+(dx+1) = foreground) is
/// simple for 8-connected foreground / 4-connected background.
[[nodiscard]] bool is_simple_point_2d(std::uint32_t neighborhood9);

/// Reinitialises phi (2D) with the Russo–Smereka scheme; never changes a sign.
void reinitialize(Grid2& phi, double half_width, int iterations, SpatialScheme scheme = SpatialScheme::Weno5);

class Evolution2D {
public:
  /// Borrows phi (must outlive this); clamps it to the band.
  Evolution2D(Grid2& phi, Evolution2DOptions options);
  double step();
  std::int64_t advance_to(double t);
  [[nodiscard]] double stable_dt() const;
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] std::int64_t steps() const { return steps_; }
  [[nodiscard]] double last_dt() const { return last_dt_; }
  [[nodiscard]] std::int64_t topology_rejections() const { return rejections_; }
  [[nodiscard]] std::int64_t reinitializations() const { return reinitializations_; }
  [[nodiscard]] const Evolution2DOptions& options() const { return options_; }

private:
  void take_step(double dt);
  void substep(const std::vector<double>& in, double t, double dt, double alpha, double beta,
               std::vector<double>& out) const;

  Grid2* phi_;
  Evolution2DOptions options_;
  double time_ = 0.0, last_dt_ = 0.0, moved_ = 0.0;
  mutable double speed_ = 0.0;
  std::int64_t steps_ = 0, rejections_ = 0, reinitializations_ = 0;
  std::vector<std::size_t> band_; ///< nodes updated this step
  std::vector<double> start_, a_, b_;
};

} // namespace surfeltex::evolve2d
