#pragma once
/// @file analytic_shapes.h
/// @brief Analytic SdfSource shapes for tests, benchmarks and demos: sphere, torus,
/// dumbbell (two balls joined by a thin neck) and a 3D star (a ball with six capsule arms).
///
/// Distances are exact for the sphere and torus; unions (dumbbell, star) use min(), which is
/// exact outside and has the right sign inside (reinitialisation makes it exact).
/// Seed points are found on a lattice of spacing `seed_spacing` over the shape's bounding
/// box and projected onto the surface.

#include "levelset/numerics/sdf_source.h"

#include <vector>

namespace levelset::testing {

/// Base for analytic shapes: seeds computed lazily from distance() and bounds().
class AnalyticShape : public numerics::SdfSource {
public:
  /// @param seed_spacing lattice spacing for the seed search (use the grid spacing)
  explicit AnalyticShape(double seed_spacing);
  [[nodiscard]] const std::vector<Vec3>& seed_points() const override;
  [[nodiscard]] double signed_distance(const Vec3& p) const override { return distance(p); }
  [[nodiscard]] virtual double distance(const Vec3& p) const = 0;
  /// Axis-aligned box containing the surface: lower, upper corner.
  virtual void bounds(Vec3& lower, Vec3& upper) const = 0;
  /// Enclosed volume, exact where known (used by tests).
  [[nodiscard]] virtual double volume() const = 0;

protected:
  void compute_seeds(); ///< call at the end of a derived constructor

private:
  double seed_spacing_;
  std::vector<Vec3> seeds_;
};

class SphereShape final : public AnalyticShape {
public:
  SphereShape(const Vec3& center, double radius, double seed_spacing);
  [[nodiscard]] double distance(const Vec3& p) const override;
  void bounds(Vec3& lower, Vec3& upper) const override;
  [[nodiscard]] double volume() const override;
  [[nodiscard]] const Vec3& center() const { return center_; }
  [[nodiscard]] double radius() const { return radius_; }

private:
  Vec3 center_;
  double radius_;
};

/// Torus around the z axis through `center`: major radius R, tube radius r (genus 1).
class TorusShape final : public AnalyticShape {
public:
  TorusShape(const Vec3& center, double major_radius, double minor_radius, double seed_spacing);
  [[nodiscard]] double distance(const Vec3& p) const override;
  void bounds(Vec3& lower, Vec3& upper) const override;
  [[nodiscard]] double volume() const override;

private:
  Vec3 center_;
  double major_, minor_;
};

/// Two balls of radius `ball_radius` at center +- (half_distance, 0, 0), joined by a
/// cylinder (capsule) of radius `neck_radius` along x. Under curvature flow the neck
/// pinches off first unless topology is preserved.
class DumbbellShape final : public AnalyticShape {
public:
  DumbbellShape(const Vec3& center, double half_distance, double ball_radius, double neck_radius,
                double seed_spacing);
  [[nodiscard]] double distance(const Vec3& p) const override;
  void bounds(Vec3& lower, Vec3& upper) const override;
  [[nodiscard]] double volume() const override; ///< approximate (balls + neck between them)

private:
  Vec3 center_;
  double half_distance_, ball_radius_, neck_radius_;
};

/// A 3D star: a ball of radius `core_radius` with six capsule arms of radius `arm_radius`
/// reaching `arm_length` from the centre along +-x, +-y, +-z.
class StarShape final : public AnalyticShape {
public:
  StarShape(const Vec3& center, double core_radius, double arm_radius, double arm_length, double seed_spacing);
  [[nodiscard]] double distance(const Vec3& p) const override;
  void bounds(Vec3& lower, Vec3& upper) const override;
  [[nodiscard]] double volume() const override; ///< approximate

private:
  Vec3 center_;
  double core_, arm_radius_, arm_length_;
};

/// Distance from p to the capsule (segment a-b inflated by radius r).
[[nodiscard]] double capsule_distance(const Vec3& p, const Vec3& a, const Vec3& b, double r);

} // namespace levelset::testing
