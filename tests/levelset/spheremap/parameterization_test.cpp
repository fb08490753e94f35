// Spherical parameterization: frames, projections, and "a sphere maps to itself".
#include "levelset/spheremap/parameterization.h"
#include "levelset/base/error.h"
#include "levelset/surfels/xyzn.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <numbers>

using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::surfelgraph;
using namespace levelset::spheremap;

namespace {

using mapping_test::angle_between;

TrackedSurface tracked(const SurfelCloud& m) { return {m.positions, m.normals}; }

} // namespace

TEST(SphereFrame, AnglesFollowTheConvention) {
  const SphereFrame f; // pole +Z, zero +X
  EXPECT_NEAR(f.angles({0, 0, 1}).x, 0.0, 1e-15);
  EXPECT_NEAR(f.angles({0, 0, -1}).x, std::numbers::pi, 1e-15);
  const Vec2 x = f.angles({1, 0, 0});
  EXPECT_NEAR(x.x, std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(x.y, 0.0, 1e-15);
  EXPECT_NEAR(f.angles({0, 1, 0}).y, std::numbers::pi / 2, 1e-15); // counter-clockwise about +Z
  EXPECT_NEAR(f.angles({0, -1, 0}).y, 3 * std::numbers::pi / 2, 1e-15);
  EXPECT_GE(f.angles({1, -1e-17, 0}).y, 0.0);
  EXPECT_LT(f.angles({1, -1e-17, 0}).y, 2 * std::numbers::pi);
}

TEST(SphereFrame, DirectionInvertsAngles) {
  const SphereFrame f = SphereFrame::from_axes({1, 2, 3}, {1, 1, 0}, {0, 0, 2});
  EXPECT_NEAR(glm::dot(f.pole, f.zero), 0.0, 1e-15);
  for (double t = 0.05; t < 3.1; t += 0.37)
    for (double p = 0.0; p < 6.28; p += 0.41) {
      const Vec2 back = f.angles(f.direction({t, p}));
      EXPECT_NEAR(back.x, t, 1e-12);
      EXPECT_NEAR(back.y, p, 1e-12);
    }
}

TEST(SphereFrame, RejectsDegenerateAxes) {
  EXPECT_THROW((void)SphereFrame::from_axes({}, {0, 0, 1}, {0, 0, 3}), levelset::Error);
  EXPECT_THROW((void)SphereFrame::from_axes({}, {0, 0, 0}, {1, 0, 0}), levelset::Error);
}

TEST(Parameterization, DefaultUvIsThetaOverPiPhiOverTwoPi) {
  EXPECT_EQ(default_uv({std::numbers::pi / 2, std::numbers::pi}, UvLayout::ThetaPhi), Vec2(0.5, 0.5));
  const Vec2 uv = default_uv({std::numbers::pi / 4, std::numbers::pi / 2}, UvLayout::ThetaPhi);
  EXPECT_DOUBLE_EQ(uv.x, 0.25);
  EXPECT_DOUBLE_EQ(uv.y, 0.25);
  const Vec2 eq = default_uv({std::numbers::pi / 4, std::numbers::pi / 2}, UvLayout::PhiTheta);
  EXPECT_DOUBLE_EQ(eq.x, 0.25);
  EXPECT_DOUBLE_EQ(eq.y, 0.25);
  EXPECT_EQ(uv_layout_from_string(to_string(UvLayout::PhiTheta)), UvLayout::PhiTheta);
  for (auto p : {SphereProjection::Radial, SphereProjection::RayCast, SphereProjection::Normal,
                 SphereProjection::Harmonic, SphereProjection::Tutte})
    EXPECT_EQ(projection_from_string(to_string(p)), p);
  EXPECT_THROW((void)projection_from_string("bogus"), levelset::Error);
}

// Done-when: "A sphere maps to itself: every surfel's (theta, phi) equals its own direction
// within 1e-3 rad" -- on the shared sphere model (radial projection: its mesh normals are
// off by up to 0.03 rad near the clustered poles, so the normal-based projections are checked
// on an exact sphere below).
TEST(SphereMapsToItself, SharedSphereModel) {
  const SurfelCloud m = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  ParameterizationOptions o;
  o.projection = SphereProjection::Radial;
  o.center = Vec3(0.0); // the sphere's true centre
  const Parameterization p = parameterize(tracked(m), o);
  ASSERT_EQ(p.size(), m.size());
  const SphereFrame f;
  double worst = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    worst = std::max(worst, angle_between(p.directions[i], m.positions[i]));
    const Vec2 own = f.angles(m.positions[i]);
    const Vec2 got = p.angles(i);
    EXPECT_NEAR(got.x, own.x, 1e-3) << i;
    if (std::sin(own.x) > 1e-3) { // phi is undefined at the poles
      double dphi = std::abs(got.y - own.y);
      dphi = std::min(dphi, 2 * std::numbers::pi - dphi);
      EXPECT_LT(dphi * std::sin(own.x), 1e-3) << i;
    }
  }
  EXPECT_LT(worst, 1e-3);
}

class ExactSphereMapsToItself : public ::testing::TestWithParam<SphereProjection> {};

TEST_P(ExactSphereMapsToItself, EveryProjection) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(5000, 10.0);
  ParameterizationOptions o;
  o.projection = GetParam();
  const Parameterization p = parameterize(tracked(m), o); // centre = centroid (not exactly 0)
  const SphereFrame f;
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_LT(angle_between(p.directions[i], m.positions[i]), 1e-3) << i;
    EXPECT_NEAR(p.angles(i).x, f.angles(m.positions[i]).x, 1e-3) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(AllProjections, ExactSphereMapsToItself,
                         ::testing::Values(SphereProjection::Radial, SphereProjection::RayCast,
                                           SphereProjection::Normal));

TEST(Parameterization, OffCentreSphereWithCentroidCentre) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(2000, 3.0, {5, -2, 1});
  const Parameterization p = parameterize(tracked(m)); // centre = centroid
  EXPECT_LT(glm::length(p.frame.center - Vec3(5, -2, 1)), 1e-3);
  for (std::size_t i = 0; i < m.size(); ++i) EXPECT_LT(angle_between(p.directions[i], m.normals[i]), 2e-3);
}

TEST(Parameterization, RayCastFollowsTheNormalToTheBoundingSphere) {
  // One surfel inside a unit sphere at (0.5, 0, 0) with normal +Y: the ray hits the sphere at
  // (0.5, sqrt(0.75), 0) (radius 1 set by a far surfel on the other side).
  TrackedSurface s{{{0.5, 0, 0}, {-1, 0, 0}}, {{0, 1, 0}, {-1, 0, 0}}};
  ParameterizationOptions o;
  o.projection = SphereProjection::RayCast;
  o.center = Vec3(0.0);
  const Parameterization p = parameterize(s, o);
  EXPECT_NEAR(p.frame.radius, 1.0, 1e-5);
  EXPECT_LT(glm::length(p.directions[0] - glm::normalize(Vec3(0.5, std::sqrt(0.75), 0))), 1e-5);
}

TEST(Parameterization, FrameFromTwoSurfels) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(500);
  ParameterizationOptions o;
  o.center = Vec3(0.0);
  o.pole_surfel = 10;
  o.zero_surfel = 250;
  const Parameterization p = parameterize(tracked(m), o);
  EXPECT_NEAR(p.angles(10).x, 0.0, 1e-9);
  EXPECT_NEAR(std::min(p.angles(250).y, 2 * std::numbers::pi - p.angles(250).y), 0.0, 1e-9);
  o.pole_surfel = 500;
  EXPECT_THROW((void)parameterize(tracked(m), o), levelset::Error);
}

TEST(Parameterization, RejectsBadInput) {
  EXPECT_THROW((void)parameterize({}), levelset::Error);
  TrackedSurface s{{{1, 0, 0}}, {}};
  EXPECT_THROW((void)parameterize(s), levelset::Error);
}

TEST(Parameterization, CancelsThroughTheInterrupter) {
  struct Cancel : Interrupter {
    bool was_interrupted(double) override { return true; }
  } cancel;
  const SurfelCloud m = mapping_test::fibonacci_sphere(100);
  EXPECT_THROW((void)parameterize(tracked(m), {}, &cancel), Cancelled);
}

TEST(StarShaped, SphereIsAndBunnyIsNot) {
  const SurfelCloud sphere = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  EXPECT_DOUBLE_EQ(star_shaped_fraction(tracked(sphere), centroid(sphere.positions)), 1.0);
  const SurfelCloud bunny = read_xyzn(mapping_test::test_model("bunny_coarse.xyzn"));
  const double f = star_shaped_fraction(tracked(bunny), centroid(bunny.positions));
  EXPECT_LT(f, 0.99); // the README says 7.4 % of the area faces the centroid
  EXPECT_GT(f, 0.5);
}
