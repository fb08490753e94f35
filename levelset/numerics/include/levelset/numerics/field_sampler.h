#pragma once
/// @file field_sampler.h
/// @brief The contract between the level-set evolution and everything that reads it
/// (surfel tracking, parameterization, diagnostics).
///
/// A FieldSampler answers point queries in world coordinates on one time level of the
/// evolving level set. Implementations interpolate trilinearly from grid nodes.
/// All methods are const and thread-safe (trackers query from many threads).

#include "levelset/numerics/grid_geometry.h"

namespace levelset::numerics {

/// Value, gradient and mean curvature of a field at one point (FieldSampler::sample()).
struct FieldSample {
  double value = 0.0;
  Vec3 gradient{0.0};
  double curvature = 0.0; ///< 0 when not asked for
};

class FieldSampler {
public:
  virtual ~FieldSampler() = default;
  /// phi(p): signed distance, negative inside; clamped to +-(band half-width) far away.
  [[nodiscard]] virtual double value(const Vec3& p) const = 0;
  /// grad phi(p) (not normalised).
  [[nodiscard]] virtual Vec3 gradient(const Vec3& p) const = 0;
  /// Mean curvature kappa = div(grad phi / |grad phi|) at p (positive on a sphere: 2/R in 3D).
  [[nodiscard]] virtual double curvature(const Vec3& p) const = 0;
  /// Velocity with which the interface point p moves in this time level:
  /// V_ext(p) + F(p) * n(p), with F the normal speed (a - b*kappa) and n the unit normal.
  [[nodiscard]] virtual Vec3 velocity(const Vec3& p) const = 0;
  /// value(p), gradient(p) and, with `with_curvature`, curvature(p) at once; implementations
  /// share the work between them (the tracker asks for value and gradient per Newton step).
  [[nodiscard]] virtual FieldSample sample(const Vec3& p, bool with_curvature = true) const {
    return FieldSample{value(p), gradient(p), with_curvature ? curvature(p) : 0.0};
  }
  /// The grid the values live on.
  [[nodiscard]] virtual const GridGeometry& geometry() const = 0;
};

} // namespace levelset::numerics
