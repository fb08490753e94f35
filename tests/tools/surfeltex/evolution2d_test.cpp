// 2D mode: circle under curvature flow (R^2 = R0^2 - 2 b t) and normal motion with the
// observed order per accuracy level, rigid rotation of a circle (area loss), 2D topology.
#include "evolve2d/evolution2d.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

using namespace levelset;
using namespace levelset::numerics;
using namespace surfeltex::evolve2d;

namespace {

GridGeometry2 square(int nodes, double half_extent = 0.5) {
  GridGeometry2 g;
  g.origin = Vec2(-half_extent);
  g.dims = Index2(nodes);
  g.spacing = 2 * half_extent / (nodes - 1);
  return g;
}

double mean_radius(const Grid2& phi, const Vec2& c) {
  const auto pts = zero_crossings(phi);
  double s = 0.0;
  for (const Vec2& p : pts) s += glm::length(p - c);
  return pts.empty() ? 0.0 : s / double(pts.size());
}

double circle_error(int nodes, Accuracy acc, double r0, double a, double b, double t) {
  Grid2 phi = grid_from_function(square(nodes), [&](const Vec2& p) { return glm::length(p) - r0; });
  Evolution2DOptions opt;
  opt.accuracy = acc;
  opt.motion.normal_speed = a;
  opt.motion.curvature_coefficient = b;
  Evolution2D evo(phi, opt);
  evo.advance_to(t);
  const double exact = b > 0 ? std::sqrt(r0 * r0 - 2 * b * t) : r0 + a * t;
  return std::abs(mean_radius(phi, Vec2(0.0)) - exact);
}

const Accuracy kAll[] = {Accuracy::Low, Accuracy::Medium, Accuracy::High, Accuracy::VeryHigh};

} // namespace

TEST(Evolution2D, CircleUnderCurvatureFlow) {
  // Central differences and dt ~ h^2: second order for every level. Measured 4.5e-4 ->
  // 1.1e-4 -> 2.8e-5 -> 7.1e-6 (33 to 257 nodes, orders 1.98 / 2.01 / 1.98, High). Before
  // the band went from 4 to 8 voxels the clamp's corner reached the front between the
  // reinitialisations (every 5 steps) and the errors stalled: 4.9e-4, 1.5e-4, 8.9e-5,
  // 1.2e-4 (orders 1.69 / 0.77 / -0.37).
  double low_65 = 0.0;
  for (Accuracy acc : kAll) {
    const double e1 = circle_error(33, acc, 0.3, 0.0, 1.0, 0.02), e2 = circle_error(65, acc, 0.3, 0.0, 1.0, 0.02);
    const double order = std::log2(e1 / e2);
    std::printf("2D curvature %-10s %.3e %.3e order %.2f\n", to_string(acc), e1, e2, order);
    EXPECT_LT(e2, 1.5e-4) << to_string(acc);
    EXPECT_GT(order, 1.9) << to_string(acc);
    if (acc == Accuracy::Low) low_65 = e2;
  }
  // The next halving too (one level: 2622 steps), where the 4-voxel band went backwards.
  const double low_129 = circle_error(129, Accuracy::Low, 0.3, 0.0, 1.0, 0.02);
  std::printf("2D curvature low 129 nodes %.3e order %.2f\n", low_129, std::log2(low_65 / low_129));
  EXPECT_GT(std::log2(low_65 / low_129), 1.9);
}

TEST(Evolution2D, CurvatureFlowReinitialisesOnDemandOnceTheFrontMovedAVoxel) {
  // R^2 = 0.09 - 2t: to t = 0.02 the front moves 0.3 - sqrt(0.05) = 0.076, 4.9 voxels at
  // h = 1/64. With reinit_every = 0 the distance trigger must count the curvature speed
  // (it once counted only |V| + |a| and never fired for pure curvature flow).
  const auto run = [](double reinit_distance) {
    Grid2 phi = grid_from_function(square(65), [](const Vec2& p) { return glm::length(p) - 0.3; });
    Evolution2DOptions opt;
    opt.motion.curvature_coefficient = 1.0;
    opt.reinit_every = 0;
    opt.reinit_distance = reinit_distance;
    Evolution2D evo(phi, opt);
    evo.advance_to(0.02);
    const double error = std::abs(mean_radius(phi, Vec2(0.0)) - std::sqrt(0.09 - 0.04));
    return std::pair{evo.reinitializations(), error};
  };
  const auto [on_demand, error] = run(1.0);
  std::printf("2D on demand: %lld reinitialisations, radius error %.3e\n", (long long)on_demand, error);
  EXPECT_GE(on_demand, 4);
  EXPECT_LE(on_demand, 8);
  EXPECT_LT(error, 2e-3);
  EXPECT_EQ(run(0.0).first, 0); // both triggers off: never
}

TEST(Evolution2D, CircleUnderNormalMotion) {
  // Expected: 1 for Euler (Low; Medium shows 1.8 since ENO2's error dominates), 2 for
  // High and VeryHigh, whose reinitialisations (Russo-Smereka's second-order subcell fix,
  // every 5 steps and every voxel of motion) cap them at 2 - without them, on a band over
  // the whole grid, VeryHigh goes at order 4-6. Measured 0.97 / 1.84 / 1.86 / 1.63; VeryHigh
  // reaches 1.98 and 2.37 over the next two halvings (docs/numerics.md).
  const double min_order[] = {0.9, 1.5, 1.7, 1.4};
  int level = 0;
  for (Accuracy acc : kAll) {
    const double e1 = circle_error(33, acc, 0.2, 1.0, 0.0, 0.15), e2 = circle_error(65, acc, 0.2, 1.0, 0.0, 0.15);
    const double order = std::log2(e1 / e2);
    std::printf("2D normal    %-10s %.3e %.3e order %.2f\n", to_string(acc), e1, e2, order);
    EXPECT_GT(order, min_order[level++]) << to_string(acc);
    if (acc == Accuracy::VeryHigh) {
      EXPECT_LT(e2, 3e-6); // 1e-4 voxel
    }
  }
}

namespace {
double rotation_area_loss(int nodes, Accuracy acc) {
  const Vec2 c(0.0, 0.25);
  Grid2 phi = grid_from_function(square(nodes), [&](const Vec2& p) { return glm::length(p - c) - 0.15; });
  const double area0 = enclosed_area(phi);
  Evolution2DOptions opt;
  opt.accuracy = acc;
  opt.motion.velocity = [](const Vec2& p, double) { return Vec2(-2 * M_PI * p.y, 2 * M_PI * p.x); };
  Evolution2D evo(phi, opt);
  evo.advance_to(1.0);
  EXPECT_NEAR(mean_radius(phi, c), 0.15, 0.5 * phi.geometry().spacing); // back where it started
  return std::abs(enclosed_area(phi) - area0) / area0;
}
} // namespace

TEST(Evolution2D, RigidRotationKeepsTheArea) {
  const double loss128 = rotation_area_loss(128, Accuracy::VeryHigh);
  const double loss256 = rotation_area_loss(256, Accuracy::VeryHigh);
  std::printf("rotation area loss: 128^2 %.4f %%, 256^2 %.4f %%\n", 100 * loss128, 100 * loss256);
  EXPECT_LT(loss128, 0.01);
  EXPECT_LT(loss256, 0.001);
}

TEST(Evolution2D, SimplePoints) {
  auto bit = [](int dx, int dy) { return 1u << ((dy + 1) * 3 + dx + 1); };
  EXPECT_FALSE(is_simple_point_2d(0));                           // isolated
  EXPECT_TRUE(is_simple_point_2d(bit(-1, 0)));                    // end of a line
  EXPECT_FALSE(is_simple_point_2d(bit(-1, 0) | bit(1, 0)));       // middle of a line
  EXPECT_TRUE(is_simple_point_2d(bit(-1, 0) | bit(-1, 1) | bit(0, 1))); // corner of a blob
  EXPECT_FALSE(is_simple_point_2d(0x1ffu & ~bit(0, 0)));         // interior: would make a hole
}

TEST(Evolution2D, GrowingCirclesDoNotMergeWithTopologyPreservation) {
  auto two = [](const Vec2& p) {
    return std::min(glm::length(p - Vec2(-0.2, 0.0)), glm::length(p - Vec2(0.2, 0.0))) - 0.15;
  };
  for (bool preserve : {false, true}) {
    Grid2 phi = grid_from_function(square(65), two);
    EXPECT_EQ(count_components(phi, true), 2);
    Evolution2DOptions opt;
    opt.accuracy = Accuracy::High;
    opt.motion.normal_speed = 1.0;
    opt.preserve_topology = preserve;
    Evolution2D evo(phi, opt);
    evo.advance_to(0.1); // fronts meet at t = 0.05
    EXPECT_EQ(count_components(phi, true), preserve ? 2 : 1);
    if (preserve) {
      EXPECT_GT(evo.topology_rejections(), 0);
    }
  }
}

TEST(Evolution2D, StarBecomesConvexUnderCurvatureFlow) {
  Grid2 phi = grid_from_polygon(square(65), star_curve(Vec2(0.0), 0.3, 0.3, 5));
  auto min_kappa = [&] {
    double k = 1e9;
    const Index2 d = phi.geometry().dims;
    for (int j = 1; j + 1 < d.y; ++j)
      for (int i = 1; i + 1 < d.x; ++i) {
        const double v = phi.values()[phi.index(i, j)];
        if (std::abs(v) < 0.5 * phi.geometry().spacing) k = std::min(k, phi.node_curvature(i, j));
      }
    return k;
  };
  EXPECT_LT(min_kappa(), 0.0);
  Evolution2DOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.preserve_topology = true;
  Evolution2D evo(phi, opt);
  const double area0 = enclosed_area(phi);
  while (min_kappa() < 0.0 && evo.time() < 0.05) evo.step();
  EXPECT_GE(min_kappa(), 0.0);
  // curve shortening flow of a simple closed curve loses area at dA/dt = -2 pi b (Gauss–Bonnet)
  EXPECT_NEAR((area0 - enclosed_area(phi)) / evo.time(), 2 * M_PI, 0.02 * 2 * M_PI);
  EXPECT_LT(evo.time(), 0.05);
  EXPECT_EQ(count_components(phi, true), 1);
  EXPECT_EQ(count_components(phi, false), 1);
}

TEST(Evolution2D, PolygonDistanceAndCurves) {
  const std::vector<Vec2> square_poly = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_NEAR(polygon_signed_distance(square_poly, Vec2(0.5, 0.5)), -0.5, 1e-12);
  EXPECT_NEAR(polygon_signed_distance(square_poly, Vec2(2.0, 0.5)), 1.0, 1e-12);
  EXPECT_NEAR(polygon_signed_distance(square_poly, Vec2(-3.0, -4.0)), 5.0, 1e-12);
  EXPECT_THROW((void)polygon_signed_distance({{0, 0}, {1, 0}}, Vec2(0.0)), std::invalid_argument);
  const auto c = circle_curve(Vec2(1, 2), 0.5, 100);
  ASSERT_EQ(c.size(), 100u);
  EXPECT_NEAR(glm::length(c[37] - Vec2(1, 2)), 0.5, 1e-12);
  EXPECT_THROW((void)star_curve(Vec2(0.0), 1.0, 1.5, 5), std::invalid_argument);
  Grid2 phi = grid_from_polygon(square(65), c);
  EXPECT_NEAR(enclosed_area(phi), 0.0, 1e-12); // circle at (1,2) is outside the domain
}
