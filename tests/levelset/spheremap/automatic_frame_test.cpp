// The automatic frame: the pole along the longest principal axis, the seam away from the front view.
#include "levelset/spheremap/automatic_frame.h"
#include "levelset/base/error.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/spheremap/pipeline.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::spheremap;

namespace {

using mapping_test::angle_between;
using mapping_test::fibonacci_sphere;

constexpr double kDegree = std::numbers::pi / 180.0;

/// The Fibonacci sphere stretched by `scale` along each axis, then turned so +X goes to `x_axis`
/// (a unit vector orthogonal to `y_axis`, which +Y goes to).
SurfelCloud ellipsoid(const Vec3& scale, const Vec3& x_axis = {1, 0, 0}, const Vec3& y_axis = {0, 1, 0},
                      std::size_t n = 3000) {
  SurfelCloud m = fibonacci_sphere(n);
  const Vec3 z_axis = glm::cross(x_axis, y_axis);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Vec3 p = m.positions[i] * scale;
    const Vec3 g = m.positions[i] / scale; // the implicit function's gradient: the normal
    m.positions[i] = p.x * x_axis + p.y * y_axis + p.z * z_axis;
    m.normals[i] = glm::normalize(g.x * x_axis + g.y * y_axis + g.z * z_axis);
  }
  return m;
}

/// Points on a capsule: the segment from -half to +half along Y inflated by `radius`, about
/// uniform in area (radii r with pi r^2 the area per surfel).
SurfelCloud capsule_along_y(double half, double radius, std::size_t n = 4000) {
  SurfelCloud m;
  const double cylinder = 2.0 * std::numbers::pi * radius * 2.0 * half;
  const double caps = 4.0 * std::numbers::pi * radius * radius;
  const std::size_t on_cylinder = std::size_t(double(n) * cylinder / (cylinder + caps));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < on_cylinder; ++i) {
    const double y = -half + 2.0 * half * (double(i) + 0.5) / double(on_cylinder);
    const Vec3 normal(std::cos(golden * double(i)), 0.0, std::sin(golden * double(i)));
    m.positions.push_back(radius * normal + Vec3(0, y, 0));
    m.normals.push_back(normal);
  }
  const SurfelCloud ball = fibonacci_sphere(n - on_cylinder);
  for (const Vec3& d : ball.positions) {
    m.positions.push_back(radius * d + Vec3(0, d.y > 0.0 ? half : -half, 0));
    m.normals.push_back(d);
  }
  m.radii.assign(m.size(), std::sqrt((cylinder + caps) / (std::numbers::pi * double(m.size()))));
  return m;
}

/// A head: an ellipsoid (0.8, 1.2, 0.9) long along Y, facing +Z with a nose bump there. Its
/// front surfels are those within 35 degrees of +Z from the centre (nose, eyes, mouth).
struct Head {
  SurfelCloud model;
  std::vector<std::size_t> face;
};

Head head() {
  const Vec3 semi(0.8, 1.2, 0.9);
  const Vec3 nose = glm::normalize(Vec3(0.0, 0.1, 1.0));
  auto radius_along = [&](const Vec3& d) {
    const double ellipsoid = 1.0 / glm::length(d / semi);
    return ellipsoid + 0.25 * std::exp(-glm::dot(d - nose, d - nose) / (0.25 * 0.25));
  };
  auto surface = [&](const Vec3& d) { return radius_along(glm::normalize(d)) * glm::normalize(d); };
  Head h;
  h.model = fibonacci_sphere(6000);
  for (std::size_t i = 0; i < h.model.size(); ++i) {
    const Vec3 d = h.model.positions[i];
    // The normal from two tangents of the radial surface (central differences).
    const Vec3 t1 = glm::normalize(glm::cross(d, std::abs(d.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
    const Vec3 t2 = glm::cross(d, t1);
    const double e = 1e-5;
    const Vec3 du = surface(d + e * t1) - surface(d - e * t1), dv = surface(d + e * t2) - surface(d - e * t2);
    h.model.positions[i] = surface(d);
    h.model.normals[i] = glm::normalize(glm::cross(du, dv));
    if (glm::dot(h.model.normals[i], d) < 0.0) h.model.normals[i] = -h.model.normals[i];
    if (angle_between(d, Vec3(0, 0, 1)) < 35.0 * kDegree) h.face.push_back(i);
  }
  h.model.radii.clear(); // unknown: equal weights
  return h;
}

/// Angle (radians) from a direction to the half great circle phi = 0 (pole to pole through `zero`).
double angle_from_seam(const SphereFrame& frame, const Vec3& d) {
  const Vec2 tp = frame.angles(d);
  if (std::cos(tp.y) <= 0.0) return std::min(tp.x, std::numbers::pi - tp.x); // nearest seam point: a pole
  return std::asin(std::min(1.0, std::sin(tp.x) * std::abs(std::sin(tp.y))));
}

/// `got` points along `want` within `degrees` (sampled shapes are symmetric only so far).
void expect_parallel(const Vec3& got, const Vec3& want, double degrees = 1e-3) {
  EXPECT_LT(angle_between(got, want), degrees * kDegree) << got.x << "," << got.y << "," << got.z;
}

} // namespace

TEST(AutomaticPole, LongestAxisOfAnEllipsoid) {
  expect_parallel(automatic_pole(ellipsoid({3, 1, 1}).positions), {1, 0, 0});
  expect_parallel(automatic_pole(ellipsoid({1, 1, 2.5}).positions), {0, 0, 1});
  // Turned off the coordinate axes: the sign rule makes the largest component (y) positive.
  const Vec3 along = glm::normalize(Vec3(1, -2, 0.5));
  const Vec3 across = glm::normalize(glm::cross(along, Vec3(0, 0, 1)));
  const SurfelCloud m = ellipsoid({2, 1, 0.7}, along, across);
  expect_parallel(automatic_pole(m.positions), -along);
  expect_parallel(automatic_pole(m.positions, m.radii), -along);
}

TEST(AutomaticPole, CapsuleAlongY) {
  const SurfelCloud m = capsule_along_y(1.5, 0.5);
  expect_parallel(automatic_pole(m.positions, m.radii), {0, 1, 0}, 0.05);
}

TEST(AutomaticPole, RoundModelsKeepZ) {
  const SurfelCloud sphere = fibonacci_sphere(2000, 4.0, {1, 2, 3});
  EXPECT_EQ(automatic_pole(sphere.positions, sphere.radii), Vec3(0, 0, 1));
  // A cube's principal axes are all equal too, and a disc's two longest are.
  const SurfelCloud disc = ellipsoid({2, 2, 0.2});
  EXPECT_EQ(automatic_pole(disc.positions), Vec3(0, 0, 1));
  // Within the tie ratio (extents 3 % apart) the axis is not taken either.
  EXPECT_EQ(automatic_pole(ellipsoid({1.03, 1, 1}).positions), Vec3(0, 0, 1));
}

TEST(AutomaticPole, SplatAreasWeighNotSampleCounts) {
  // A unit sphere sampled ten times as densely within 25 degrees of +-X, each splat's r^2 its
  // share of the area: weighted it is round (+Z); counted per surfel it looks long along X.
  SurfelCloud m;
  const double cap = 25.0 * kDegree;
  const SurfelCloud coarse = fibonacci_sphere(3000), dense = fibonacci_sphere(30000);
  for (const SurfelCloud* s : {&coarse, &dense})
    for (std::size_t i = 0; i < s->size(); ++i) {
      const bool in_cap = std::abs(s->positions[i].x) > std::cos(cap);
      if (in_cap != (s == &dense)) continue;
      m.positions.push_back(s->positions[i]);
      m.radii.push_back(s->radii[i]);
    }
  EXPECT_EQ(automatic_pole(m.positions, m.radii), Vec3(0, 0, 1));
  expect_parallel(automatic_pole(m.positions), {1, 0, 0}, 0.1);
}

TEST(AutomaticPole, RefusesBadInput) {
  EXPECT_THROW((void)automatic_pole({}), Error);
  const std::vector<Vec3> points{{0, 0, 0}, {1, 0, 0}};
  const std::vector<double> radii{1.0};
  EXPECT_THROW((void)automatic_pole(points, radii), Error);
}

TEST(AutomaticZero, SeamTowardsMinusZAwayFromTheFrontView) {
  EXPECT_EQ(automatic_zero({1, 0, 0}), Vec3(0, 0, -1));
  EXPECT_EQ(automatic_zero({0, 1, 0}), Vec3(0, 0, -1));
  const Vec3 tilted = glm::normalize(Vec3(1, 0, 1));
  const Vec3 zero = automatic_zero(tilted);
  EXPECT_NEAR(glm::dot(zero, tilted), 0.0, 1e-15);
  expect_parallel(zero, Vec3(1, 0, -1)); // -Z as far as it is orthogonal to the pole
  // A pole (nearly) along Z: +X, so +Z, +X stays the layout of round models.
  EXPECT_EQ(automatic_zero({0, 0, 1}), Vec3(1, 0, 0));
  expect_parallel(automatic_zero(glm::normalize(Vec3(0, 0.3, 1))), {1, 0, 0});
  EXPECT_THROW((void)automatic_zero({0, 0, 0}), Error);
}

TEST(AutomaticFrame, RoundModelsMapAsWithTheFixedFrame) {
  const SurfelCloud m = fibonacci_sphere(3000, 2.0);
  const TrackedSurface s{m.positions, m.normals, m.radii};
  ParameterizationOptions fixed;
  fixed.pole = Vec3(0, 0, 1);
  fixed.zero = Vec3(1, 0, 0);
  const Parameterization automatic = parameterize(s), given = parameterize(s, fixed);
  EXPECT_EQ(automatic.frame.pole, given.frame.pole);
  EXPECT_EQ(automatic.frame.zero, given.frame.zero);
  for (std::size_t i = 0; i < m.size(); ++i) ASSERT_EQ(automatic.default_uv(i), given.default_uv(i)) << i;
}

TEST(AutomaticFrame, GivenAxesAndSurfelsWin) {
  const SurfelCloud m = ellipsoid({3, 1, 1});
  const TrackedSurface s{m.positions, m.normals, m.radii};
  const Vec3 pole = automatic_pole(m.positions, m.radii);
  expect_parallel(pole, {1, 0, 0}, 0.05);
  EXPECT_EQ(parameterize(s).frame.pole, pole);
  expect_parallel(parameterize(s).frame.zero, automatic_zero(pole), 1e-9);
  expect_parallel(parameterize(s).frame.zero, {0, 0, -1}, 0.05);
  ParameterizationOptions o;
  o.pole = Vec3(0, 2, 0);
  EXPECT_EQ(parameterize(s, o).frame.pole, Vec3(0, 1, 0));
  EXPECT_EQ(parameterize(s, o).frame.zero, Vec3(0, 0, -1)); // automatic for the pole given
  o.zero = Vec3(1, 0, 0);
  EXPECT_EQ(parameterize(s, o).frame.zero, Vec3(1, 0, 0));
  ParameterizationOptions by_surfel;
  by_surfel.center = Vec3(0.0);
  by_surfel.pole_surfel = 17;
  expect_parallel(parameterize(s, by_surfel).frame.pole, m.positions[17]);
  // A phi = 0 direction along the automatic pole says which to give.
  ParameterizationOptions parallel;
  parallel.zero = -2.0 * pole;
  EXPECT_THROW((void)parameterize(s, parallel), Error);
  PipelineOptions pipeline;
  pipeline.sphere = parallel;
  EXPECT_THROW((void)parameterize_model(m, pipeline), Error);
}

TEST(AutomaticFrame, StoredDirectionsGetTheFrameOfTheRunThatWroteThem) {
  const SurfelCloud m = ellipsoid({2, 1, 0.6}, glm::normalize(Vec3(1, 1, 0)), glm::normalize(Vec3(-1, 1, 0)));
  const ModelParameterization run = parameterize_model(m);
  const Parameterization again = parameterization_from_directions(run.param.directions, m.positions, {}, m.radii);
  EXPECT_EQ(again.frame.pole, run.param.frame.pole);
  EXPECT_EQ(again.frame.zero, run.param.frame.zero);
  EXPECT_EQ(run.param.frame.pole, automatic_pole(m.positions, m.radii));
}

// Done-when of issue 22 on a head-like model: no pole and no seam on the face.
TEST(AutomaticFrame, PolesAndSeamStayOffTheFace) {
  const Head h = head();
  ASSERT_GT(h.face.size(), 300u);
  const ModelParameterization r = parameterize_model(h.model);
  expect_parallel(r.param.frame.pole, {0, 1, 0}, 1.0); // the nose tilts it a little
  double nearest_pole = std::numbers::pi, nearest_seam = std::numbers::pi;
  for (const std::size_t i : h.face) {
    const Vec3& d = r.param.directions[i];
    nearest_pole = std::min({nearest_pole, angle_between(d, r.param.frame.pole), angle_between(d, -r.param.frame.pole)});
    nearest_seam = std::min(nearest_seam, angle_from_seam(r.param.frame, d));
  }
  EXPECT_GT(nearest_pole, 30.0 * kDegree);
  EXPECT_GT(nearest_seam, 30.0 * kDegree);
  // The fixed frame of old (pole +Z, seam +X) puts the pole on the nose.
  ParameterizationOptions fixed;
  fixed.pole = Vec3(0, 0, 1);
  fixed.zero = Vec3(1, 0, 0);
  const Parameterization old = parameterization_from_directions(r.param.directions, h.model.positions, fixed);
  double old_nearest = std::numbers::pi;
  for (const std::size_t i : h.face) old_nearest = std::min(old_nearest, angle_between(r.param.directions[i], old.frame.pole));
  EXPECT_LT(old_nearest, 5.0 * kDegree);
}
