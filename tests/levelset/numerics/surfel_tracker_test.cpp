// SurfelTracker against analytic FieldSamplers (test-local): a sphere moving under
// curvature / normal motion and a rigidly rotating sphere.
#include "levelset/numerics/surfel_tracker.h"
#include "levelset/base/error.h"

#include "support/xyzn_test_io.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace levelset::numerics {
namespace {

// phi = |p - c| - R(t); every level set moves with normal speed a - b*kappa, where kappa
// is the curvature of the level set through p (2 / |p - c|), as in the PDE.
class SphereField final : public FieldSampler {
public:
  SphereField(Vec3 c, double radius, double a, double b) : c_(c), radius_(radius), a_(a), b_(b) {
    g_.origin = c - Vec3(2.0);
    g_.spacing = 0.05;
    g_.dims = Index3(81);
  }
  void set_radius(double r) { radius_ = r; }
  double value(const Vec3& p) const override { return glm::length(p - c_) - radius_; }
  Vec3 gradient(const Vec3& p) const override { return glm::normalize(p - c_); }
  double curvature(const Vec3& p) const override { return 2.0 / glm::length(p - c_); }
  Vec3 velocity(const Vec3& p) const override { return (a_ - b_ * curvature(p)) * gradient(p); }
  const GridGeometry& geometry() const override { return g_; }

private:
  Vec3 c_;
  double radius_, a_, b_;
  GridGeometry g_;
};

// The unit sphere rotating about z with angular speed w: phi does not change.
class RotatingSphere final : public FieldSampler {
public:
  explicit RotatingSphere(double w) : w_(w) {
    g_.origin = Vec3(-2.0);
    g_.spacing = 0.05;
    g_.dims = Index3(81);
  }
  double value(const Vec3& p) const override { return glm::length(p) - 1.0; }
  Vec3 gradient(const Vec3& p) const override { return glm::normalize(p); }
  double curvature(const Vec3& p) const override { return 2.0 / glm::length(p); }
  Vec3 velocity(const Vec3& p) const override { return w_ * Vec3(-p.y, p.x, 0.0); }
  const GridGeometry& geometry() const override { return g_; }

private:
  double w_;
  GridGeometry g_;
};

std::vector<Vec3> sphere_points(std::size_t n, double R, const Vec3& c) {
  return testing::fibonacci_sphere(n, R, c).positions;
}

// Runs `steps` steps of size dt with an RK scheme of `stages` stages; the field's radius
// follows the exact law so on_step_end's projection sees the true time level.
template <typename RadiusLaw>
void run(SurfelTracker& tracker, SphereField& field, int stages, double dt, int steps, RadiusLaw radius) {
  for (int n = 0; n < steps; ++n) {
    const double t0 = n * dt;
    // stage input times of the TVD-RK schemes: RK2 {t, t+dt}; RK3 {t, t+dt, t+dt/2}
    const double stage_times[3] = {t0, t0 + dt, t0 + 0.5 * dt};
    for (int s = 0; s < stages; ++s) {
      field.set_radius(radius(stage_times[s]));
      tracker.on_stage(field, dt, s, stages);
    }
    field.set_radius(radius(t0 + dt));
    tracker.on_step_end(field, t0 + dt, n + 1);
  }
}

double mean_radius(const SurfelTracker& tracker, const Vec3& c) {
  double sum = 0.0;
  for (const TrackedSurfel& s : tracker.surfels()) sum += glm::length(s.position - c);
  return sum / double(tracker.size());
}

TEST(SurfelTracker, ShrinkingSphereFollowsCurvatureFlowLaw) {
  const Vec3 c(0.3, -0.1, 0.2);
  const double R0 = 1.0, b = 1.0;
  const auto law = [&](double t) { return std::sqrt(R0 * R0 - 4.0 * b * t); };
  SphereField field(c, R0, 0.0, b);
  const auto points = sphere_points(500, R0, c);
  SurfelTracker tracker(points);
  EXPECT_EQ(tracker.project(field), 0u);
  run(tracker, field, 3, 1e-3, 150, law);
  const double R = law(0.15);
  EXPECT_NEAR(mean_radius(tracker, c), R, 1e-4);
  EXPECT_EQ(tracker.steps(), 150);
  ASSERT_EQ(tracker.size(), points.size()); // no surfel dropped
  for (std::size_t i = 0; i < tracker.size(); ++i) {
    const TrackedSurfel& s = tracker.surfels()[i];
    EXPECT_EQ(s.original, points[i]);
    EXPECT_LT(std::abs(field.value(s.position)), 1e-3 * field.geometry().spacing);
    // radial motion: the direction from the centre is unchanged, the normal is radial
    EXPECT_NEAR(glm::dot(glm::normalize(s.position - c), glm::normalize(points[i] - c)), 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(s.normal, glm::normalize(s.position - c)), 1.0, 1e-12);
    EXPECT_EQ(s.cell, Index3(glm::floor(field.geometry().world_to_index(s.position))));
  }
  EXPECT_TRUE(find_coincident(tracker.positions(), 1e-6).empty());
}

TEST(SurfelTracker, NormalMotionFollowsLinearLaw) {
  const Vec3 c(0.0);
  const double R0 = 0.5, a = 0.8;
  SphereField field(c, R0, a, 0.0);
  SurfelTracker tracker(sphere_points(300, R0, c));
  run(tracker, field, 2, 2e-3, 200, [&](double t) { return R0 + a * t; });
  EXPECT_NEAR(mean_radius(tracker, c), R0 + a * 0.4, 1e-6);
}

// Without projection the tracker integrates dx/dt = v(x) alone: on a rigid rotation the
// error against the exact solution must drop with the scheme's order (1, 2, 3).
// (Radial curvature flow is no good here: Heun happens to be third order on dR/dt = -2/R.)
TEST(SurfelTracker, IntegrationOrderMatchesScheme) {
  const double w = 2.0 * std::numbers::pi;
  const RotatingSphere field(w);
  SurfelTrackerOptions options;
  options.projection_iterations = 0;
  const auto points = sphere_points(20, 1.0, Vec3(0.0));
  double errors[3][2];
  for (int stages = 1; stages <= 3; ++stages)
    for (int refine = 0; refine < 2; ++refine) {
      const int steps = 40 << refine;
      const double dt = 0.25 / steps;
      SurfelTracker tracker(points, {}, options);
      for (int n = 0; n < steps; ++n) {
        for (int s = 0; s < stages; ++s) tracker.on_stage(field, dt, s, stages);
        tracker.on_step_end(field, (n + 1) * dt, n + 1);
      }
      double worst = 0.0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const Vec3 exact(-points[i].y, points[i].x, points[i].z);
        worst = std::max(worst, glm::length(tracker.surfels()[i].position - exact));
      }
      errors[stages - 1][refine] = worst;
    }
  for (int order = 1; order <= 3; ++order) {
    const double observed = std::log2(errors[order - 1][0] / errors[order - 1][1]);
    EXPECT_NEAR(observed, double(order), 0.3) << "RK with " << order << " stages";
  }
}

TEST(SurfelTracker, RotationIsIntegratedAccurately) {
  const double w = 2.0 * std::numbers::pi; // one turn per unit time
  RotatingSphere field(w);
  const auto points = sphere_points(200, 1.0, Vec3(0.0));
  SurfelTracker tracker(points);
  const int steps = 100;
  const double dt = 0.25 / steps; // a quarter turn
  for (int n = 0; n < steps; ++n) {
    for (int s = 0; s < 3; ++s) tracker.on_stage(field, dt, s, 3);
    tracker.on_step_end(field, (n + 1) * dt, n + 1);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 expected(-points[i].y, points[i].x, points[i].z);
    EXPECT_LT(glm::length(tracker.surfels()[i].position - expected), 1e-6);
  }
}

TEST(SurfelTracker, ProjectionSnapsPerturbedPointsOntoZeroSet) {
  SphereField field(Vec3(0.0), 1.0, 0.0, 0.0);
  auto points = sphere_points(100, 1.0, Vec3(0.0));
  for (std::size_t i = 0; i < points.size(); ++i) points[i] *= (i % 2 == 0 ? 1.04 : 0.97);
  SurfelTracker tracker(points);
  EXPECT_EQ(tracker.project(field), 0u);
  for (const double r : tracker.residuals(field)) EXPECT_LT(std::abs(r), 1e-3 * field.geometry().spacing);
  for (const double k : tracker.curvatures(field)) EXPECT_NEAR(k, 2.0, 1e-6);
  for (const Vec3& n : tracker.normals()) EXPECT_NEAR(glm::length(n), 1.0, 1e-12);
}

TEST(SurfelTracker, CoincidentPointsAreDetected) {
  std::vector<Vec3> points = sphere_points(50, 1.0, Vec3(0.0));
  EXPECT_TRUE(find_coincident(points, 1e-9).empty());
  points.push_back(points[7]);                      // exactly equal
  points.push_back(points[20] + Vec3(1e-12, 0, 0)); // within tolerance
  const auto pairs = find_coincident(points, 1e-9);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].first, 7u);
  EXPECT_EQ(pairs[0].second, 50u);
  EXPECT_EQ(pairs[0].distance, 0.0);
  EXPECT_EQ(pairs[1].first, 20u);
  EXPECT_EQ(pairs[1].second, 51u);
  EXPECT_NEAR(pairs[1].distance, 1e-12, 1e-15);
}

// Gradient lines converge at a rounding tip, so projection alone can make surfels meet:
// the tracker pushes such pairs apart (in the tangent plane, order kept) and re-projects.
TEST(SurfelTracker, CloseSurfelsArePushedApartOnTheSurface) {
  SphereField field(Vec3(0.0), 1.0, 0.0, 0.0);
  auto points = sphere_points(60, 1.0, Vec3(0.0));
  const Vec3 a = points[5];
  points.push_back(a);                                   // 60: on top of 5
  points.push_back(glm::normalize(a + Vec3(0, 1e-9, 0))); // 61: 1e-9 from 5
  points.push_back(glm::normalize(a + Vec3(0, 2e-9, 0))); // 62: beyond 61
  SurfelTracker tracker(points);
  tracker.on_step_end(field, 0.0, 1);
  const double h = field.geometry().spacing;
  const auto& s = tracker.surfels();
  EXPECT_GE(tracker.separated_total(), 3u);
  EXPECT_TRUE(find_coincident(tracker.positions(), 0.9e-3 * h).empty());
  for (const TrackedSurfel& t : s) EXPECT_LT(std::abs(field.value(t.position)), 1e-3 * h);
  // order along the offset direction is kept: 5 < 61 < 62 in y
  EXPECT_LT(s[61].position.y, s[62].position.y);
  EXPECT_LT(s[5].position.y, s[62].position.y);
  // the others are untouched (they were far apart)
  EXPECT_EQ(s[0].position, points[0]);
  // and nobody moved far
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_LT(glm::length(s[i].position - points[i]), 0.01 * h);
}

// The unit sphere with phi clamped to +-3 voxels, flat beyond as in the narrow band.
class BandClampedSphere final : public FieldSampler {
public:
  BandClampedSphere() {
    g_.origin = Vec3(-2.0);
    g_.spacing = 0.05;
    g_.dims = Index3(81);
  }
  double value(const Vec3& p) const override {
    return std::clamp(glm::length(p) - 1.0, -kBand * g_.spacing, kBand * g_.spacing);
  }
  Vec3 gradient(const Vec3& p) const override {
    return std::abs(glm::length(p) - 1.0) < kBand * g_.spacing ? glm::normalize(p) : Vec3(0.0);
  }
  double curvature(const Vec3& p) const override { return 2.0 / glm::length(p); }
  Vec3 velocity(const Vec3&) const override { return Vec3(0.0); }
  const GridGeometry& geometry() const override { return g_; }

private:
  static constexpr double kBand = 3.0;
  GridGeometry g_;
};

// Surfels the surface left beyond the band (no gradient to follow back) are put at the
// nearest surfel that is on it and projected from there; with reseating off they stay lost.
TEST(SurfelTracker, SurfelsLeftBeyondTheBandAreReseatedOnTheSurface) {
  const BandClampedSphere field;
  const double h = field.geometry().spacing;
  auto points = sphere_points(200, 1.0, Vec3(0.0));
  for (std::size_t i = 0; i < points.size(); i += 10) points[i] *= 1.0 + 5.0 * h; // 20 lost
  SurfelTrackerOptions off;
  off.reseat_distance = 0.0;
  SurfelTracker stays(points, {}, off);
  EXPECT_EQ(stays.project(field), 20u);
  EXPECT_EQ(stays.reseated_total(), 0u);

  SurfelTracker tracker(points);
  EXPECT_EQ(tracker.project(field), 0u);
  EXPECT_EQ(tracker.reseated_total(), 20u);
  for (const double r : tracker.residuals(field)) EXPECT_LT(std::abs(r), 1e-3 * h);
  // Each lands next to where it was lost (at the nearest surfel on the surface, 0.25 apart
  // on this sphere), not anywhere.
  for (std::size_t i = 0; i < points.size(); i += 10)
    EXPECT_LT(glm::length(tracker.surfels()[i].position - points[i]), 0.5);
}

TEST(SurfelTracker, RejectsBadUse) {
  const auto points = sphere_points(10, 1.0, Vec3(0.0));
  SurfelTracker tracker(points);
  SphereField field(Vec3(0.0), 1.0, 0.0, 0.0);
  EXPECT_THROW(tracker.on_stage(field, 0.1, 3, 3), levelset::Error);
  EXPECT_THROW(tracker.on_stage(field, 0.1, 0, 4), levelset::Error);
  EXPECT_THROW(tracker.set_surfels({}), levelset::Error);
  EXPECT_THROW(SurfelTracker(points, std::vector<Vec3>(3)), levelset::Error);
}

} // namespace
} // namespace levelset::numerics
