// 3D evolution against analytic solutions: a sphere under mean curvature flow
// (R^2 = R0^2 - 4 b t) and under constant normal speed (R = R0 + a t), with the observed
// order of accuracy as h halves for every accuracy level; convection; time-step rules;
// thread-count independence; the StepObserver protocol.
#include "support/test_grids.h"
#include "levelset/base/error.h"
#include "support/analytic_shapes.h"
#include "levelset/numerics/diagnostics.h"
#include "levelset/numerics/evolution.h"
#include "levelset/base/parallel.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

using namespace levelset;
using namespace levelset::numerics;
using namespace levelset::testing;
using levelset::test::centred_grid;

namespace {

/// How the sphere runs below keep their band: its half-width, the reinitialisation (0 = on
/// demand, the default) and topology preservation.
struct BandPolicy {
  double half_width = 3.0;
  int reinit_every = 0;
  bool preserve_topology = false;
};

/// Mean radius of the zero crossings - exact radius after evolving a centred sphere.
double signed_sphere_error(double h, Accuracy accuracy, double r0, double a, double b, double t_end,
                           BandPolicy band = {}, CurvatureSpeed speed = CurvatureSpeed::Node) {
  const SphereShape sphere(Vec3(0.0), r0, h);
  auto phi = LevelSet::from_source(centred_grid(h, std::max(0.75, r0 + 0.25)), band.half_width, sphere);
  EvolutionOptions opt;
  opt.motion.normal_speed = a;
  opt.motion.curvature_coefficient = b;
  opt.accuracy = accuracy;
  opt.curvature_speed = speed;
  opt.reinit_every = band.reinit_every;
  opt.preserve_topology = band.preserve_topology;
  Evolution evo(phi, opt);
  evo.advance_to(t_end);
  EXPECT_NEAR(evo.time(), t_end, 1e-12);
  EXPECT_EQ(check_level_set(phi), "");
  const double exact = b > 0 ? std::sqrt(r0 * r0 - 4 * b * t_end) : r0 + a * t_end;
  return radius_stats(zero_crossings(phi), Vec3(0.0)).mean - exact;
}

/// Error of the zero crossings of a centred sphere after curvature flow by the extension
/// (half-width 5, reinitialisation on demand): signed error of their mean radius, and their
/// rms distance from the exact radius (which also sees a front that is no longer round).
struct FrontError {
  double mean = 0.0, rms = 0.0;
};
FrontError extension_front_error(double h, Accuracy accuracy, double r0, double b, double t_end) {
  const SphereShape sphere(Vec3(0.0), r0, h);
  auto phi = LevelSet::from_source(centred_grid(h, r0 + 0.25), 5.0, sphere);
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = b;
  opt.accuracy = accuracy;
  opt.curvature_speed = CurvatureSpeed::Extension;
  Evolution evo(phi, opt);
  evo.advance_to(t_end);
  EXPECT_EQ(check_level_set(phi), "");
  const double exact = std::sqrt(r0 * r0 - 4 * b * t_end);
  const std::vector<Vec3> front = zero_crossings(phi);
  double squares = 0.0;
  for (const Vec3& p : front) squares += (glm::length(p) - exact) * (glm::length(p) - exact);
  return {radius_stats(front, Vec3(0.0)).mean - exact, std::sqrt(squares / double(front.size()))};
}

double sphere_error(double h, Accuracy accuracy, double r0, double a, double b, double t_end, BandPolicy band = {}) {
  return std::abs(signed_sphere_error(h, accuracy, r0, a, b, t_end, band));
}

const Accuracy kAllAccuracies[] = {Accuracy::Low, Accuracy::Medium, Accuracy::High, Accuracy::VeryHigh};

} // namespace

TEST(Evolution, SphereUnderCurvatureFlowConvergesToTheAnalyticRadius) {
  // R0 = 1 (16 and 32 voxels), t = 0.01: the front moves 0.3 / 0.6 voxel. Curvature is
  // discretised by central differences and dt ~ h^2, so the node scheme is second order for
  // every level, here with topology preservation on, as `surfeltex evolve` runs it. The
  // clamp at the band's edge feeds an error into the curvature stencils that creeps one node
  // per step towards the front, so the band must outlast the steps between
  // reinitialisations: 6 voxels and every 5 steps. Measured: Low 2.46e-5 -> 6.68e-6 (1.88),
  // High and VeryHigh 3.13e-5 -> 8.33e-6 (1.91); Low on to h = 1/48: 2.81e-6 (order 2.1).
  // The default 3-voxel band, reinitialised on demand, went 5.3e-5 -> 2.2e-5 -> 2.5e-5
  // (1/16, 1/32, 1/48; docs/numerics.md): it buys speed, not this order.
  // Low and Medium share forward Euler, and with no hyperbolic term the spatial scheme is
  // unused, so their runs are identical: Medium reuses Low's (asserted identical on one grid).
  const double r0 = 1.0, b = 1.0, t = 0.01;
  const BandPolicy accurate{.half_width = 6.0, .reinit_every = 5, .preserve_topology = true};
  EXPECT_EQ(sphere_error(1.0 / 16, Accuracy::Low, r0, 0.0, b, t, accurate),
            sphere_error(1.0 / 16, Accuracy::Medium, r0, 0.0, b, t, accurate));
  double coarse = 0.0, fine = 0.0;
  for (Accuracy acc : kAllAccuracies) {
    if (acc != Accuracy::Medium) {
      coarse = sphere_error(1.0 / 16, acc, r0, 0.0, b, t, accurate);
      fine = sphere_error(1.0 / 32, acc, r0, 0.0, b, t, accurate);
    }
    const double order = std::log2(coarse / fine);
    std::printf("curvature %-10s err(1/16)=%.3e err(1/32)=%.3e order=%.2f\n", to_string(acc), coarse, fine, order);
    EXPECT_LT(fine, 1.2e-5) << to_string(acc);
    EXPECT_GT(order, 1.8) << to_string(acc);
  }
  const BandPolicy whole_grid{.half_width = 24.0};
  const double wide_coarse = sphere_error(1.0 / 16, Accuracy::Low, r0, 0.0, b, t, whole_grid);
  const double wide_fine = sphere_error(1.0 / 32, Accuracy::Low, r0, 0.0, b, t, whole_grid);
  const double wide_order = std::log2(wide_coarse / wide_fine);
  std::printf("curvature low, band over the whole grid: err(1/16)=%.3e err(1/32)=%.3e order=%.2f\n", wide_coarse,
              wide_fine, wide_order);
  EXPECT_GT(wide_order, 1.8);
  EXPECT_LT(wide_fine, 5e-6);
}

TEST(Evolution, SphereUnderCurvatureFlowByExtensionConvergesAtSecondOrder) {
  // The extension moves every band node with the front's fourth-order curvature at its
  // closest point, so neither the band's edge nor the O(h^2) bias of the 3x3x3 stencil
  // reaches the front. R0 = 1 to t = 0.04 (the front moves 1.3 / 2.6 voxels, past a
  // reinitialisation). Float, measured: Low 3.37e-5 -> 8.26e-6 (mean) and 3.70e-5 -> 8.89e-6
  // (rms); VeryHigh 2.64e-6 -> 8.35e-7 and 1.55e-5 -> 3.36e-6. With the 3x3x3 front curvature
  // the rms went at order 1.9 here and 0.9 from 1/32 to 1/48 (docs/numerics.md).
  const double r0 = 1.0, b = 1.0, t = 0.04;
  for (Accuracy acc : {Accuracy::Low, Accuracy::High, Accuracy::VeryHigh}) { // Medium = Low without a hyperbolic term
    const FrontError coarse = extension_front_error(1.0 / 16, acc, r0, b, t);
    const FrontError fine = extension_front_error(1.0 / 32, acc, r0, b, t);
    const double mean_order = std::log2(std::abs(coarse.mean) / std::abs(fine.mean));
    const double rms_order = std::log2(coarse.rms / fine.rms);
    std::printf("extension %-10s mean %.3e -> %.3e (order %.2f), rms %.3e -> %.3e (order %.2f)\n", to_string(acc),
                coarse.mean, fine.mean, mean_order, coarse.rms, fine.rms, rms_order);
    EXPECT_GT(mean_order, 1.5) << to_string(acc);
    EXPECT_GT(rms_order, 1.9) << to_string(acc);
    EXPECT_LT(fine.rms, 1e-5) << to_string(acc);
  }
}

TEST(Evolution, CurvatureByExtensionDoesNotSeeTheBandsEdge) {
  // Every band node moves with the front's curvature at its closest point, so the clamp at
  // the band's edge never enters a curvature stencil: a band of half-width 5 and one of 9
  // give the same front. The node scheme, High: 2.5e-5 against 1.9e-5 at h = 1/16 and
  // -7.0e-7 against 4.1e-6 at 1/32; the extension: -4.3e-6 and -1.6e-7 with either band
  // (-1.7e-6 and 7.8e-7 with the 3x3x3 front curvature).
  const double r0 = 1.0, b = 1.0, t = 0.01;
  for (const double h : {1.0 / 16, 1.0 / 32}) {
    const double narrow = signed_sphere_error(h, Accuracy::High, r0, 0.0, b, t, {.half_width = 5.0}, CurvatureSpeed::Extension);
    const double wide = signed_sphere_error(h, Accuracy::High, r0, 0.0, b, t, {.half_width = 9.0}, CurvatureSpeed::Extension);
    std::printf("extension h=1/%.0f err(half-width 5)=%.4e err(9)=%.4e\n", 1.0 / h, narrow, wide);
    EXPECT_NEAR(narrow, wide, 1e-8);
    EXPECT_LT(std::abs(narrow), 6e-6);
  }
}

TEST(Evolution, CurvatureByExtensionKeepsTheBandADistanceNearTheClamp) {
  // No reinitialisation: by t = 0.009 the front (R0 = 0.5, h = 1/32) has moved 1.2 voxels
  // towards the inner clamp, whose nodes do not move. A central gradient over a clamped
  // neighbour tilted the closest point, and the fallback's own curvature there spread
  // inward: nodes within 3 h of the front were 2.4e-3 (0.08 h) off; with one-sided
  // differences next to the clamp, 5e-5.
  const double h = 1.0 / 32, r0 = 0.5, t = 0.009;
  const SphereShape sphere(Vec3(0.0), r0, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.75), 5.0, sphere);
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.accuracy = Accuracy::High;
  opt.curvature_speed = CurvatureSpeed::Extension;
  opt.reinit_distance = 0.0;
  Evolution evo(phi, opt);
  evo.advance_to(t);
  ASSERT_EQ(evo.stats().reinitializations, 0);
  const double radius = std::sqrt(r0 * r0 - 4 * t);
  const SparseGrid<float>& grid = phi.grid();
  double worst = 0.0;
  for (std::int64_t b = 0; b < grid.block_count(); ++b)
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x) {
          const Index3 node = grid.block_origin(b) + Index3(x, y, z);
          const double value = grid.block_values(b)[local_index(x, y, z)];
          if (!grid.geometry().contains(node) || !(std::abs(value) < 3 * h)) continue;
          const double exact = glm::length(grid.geometry().node_to_world(node)) - radius;
          worst = std::max(worst, std::abs(value - exact));
        }
  std::printf("extension, no reinitialisation: worst node within 3 h off by %.2e\n", worst);
  EXPECT_LT(worst, 2e-4);
}

namespace {
/// The sphere R = 0.5 at h = 1/16 on a band of `half_width` voxels.
LevelSet small_sphere(double half_width) {
  const double h = 1.0 / 16;
  return LevelSet::from_source(centred_grid(h, 0.75), half_width, SphereShape(Vec3(0.0), 0.5, h));
}
} // namespace

TEST(Evolution, CurvatureSpeedAutoTakesTheExtensionWhereItIsSafe) {
  auto narrow = small_sphere(3.0);
  auto wide = small_sphere(5.0);
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  ASSERT_EQ(opt.curvature_speed, CurvatureSpeed::Auto);
  EXPECT_EQ(Evolution(wide, opt).options().curvature_speed, CurvatureSpeed::Extension);
  EXPECT_EQ(Evolution(narrow, opt).options().curvature_speed, CurvatureSpeed::Node);
  opt.preserve_topology = true;
  EXPECT_EQ(Evolution(wide, opt).options().curvature_speed, CurvatureSpeed::Node);
  opt.preserve_topology = false;
  opt.motion.normal_speed = 0.5;
  EXPECT_EQ(Evolution(wide, opt).options().curvature_speed, CurvatureSpeed::Node);
  EXPECT_EQ(curvature_speed_from_string(to_string(CurvatureSpeed::Auto)), CurvatureSpeed::Auto);
}

TEST(Evolution, CurvatureByExtensionRejectsWhatItCannotDo) {
  auto thin = small_sphere(3.0);
  auto wide = small_sphere(4.0);
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.curvature_speed = CurvatureSpeed::Extension;
  EXPECT_THROW(Evolution(thin, opt), levelset::Error); // band half-width < 4
  EXPECT_NO_THROW(Evolution(wide, opt));
  opt.motion.normal_speed = 1.0;
  EXPECT_THROW(Evolution(wide, opt), levelset::Error); // curvature must be the only term
  EXPECT_EQ(curvature_speed_from_string(to_string(CurvatureSpeed::Extension)), CurvatureSpeed::Extension);
  EXPECT_THROW(static_cast<void>(curvature_speed_from_string("closest")), levelset::Error);
}

TEST(Evolution, SphereUnderNormalMotionConvergesAtTheSchemesOrder) {
  // a = 1: R(t) = R0 + t. Low/Medium use forward Euler (first order in dt ~ h),
  // High/VeryHigh TVD-RK2/RK3 with ENO3/WENO5 (at least second order). Measured 1.02 /
  // 1.74 / 2.19 / 2.70.
  const double r0 = 0.35, a = 1.0, t = 0.15;
  const double min_order[] = {0.9, 1.5, 1.9, 2.4};
  int level = 0;
  for (Accuracy acc : kAllAccuracies) {
    const double coarse = sphere_error(1.0 / 16, acc, r0, a, 0.0, t);
    const double fine = sphere_error(1.0 / 32, acc, r0, a, 0.0, t);
    const double order = std::log2(coarse / fine);
    std::printf("normal    %-10s err(1/16)=%.3e err(1/32)=%.3e order=%.2f\n", to_string(acc), coarse, fine, order);
    EXPECT_LT(fine, 0.5 / 32) << to_string(acc);
    EXPECT_GT(order, min_order[level++]) << to_string(acc);
  }
}

TEST(Evolution, ShrinkingSphereWithNegativeNormalSpeed) {
  const double err = sphere_error(1.0 / 32, Accuracy::VeryHigh, 0.5, -1.0, 0.0, 0.15);
  EXPECT_LT(err, 0.1 / 32);
}

TEST(Evolution, ConvectionTranslatesASphere) {
  const double h = 1.0 / 32;
  const SphereShape sphere(Vec3(-0.2, 0.0, 0.0), 0.3, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.75), 3.0, sphere);
  EvolutionOptions opt;
  opt.motion.velocity = [](const Vec3&, double) { return Vec3(1.0, 0.5, 0.0); };
  opt.accuracy = Accuracy::VeryHigh;
  Evolution evo(phi, opt);
  // sum rule: dt = cfl h / (|u| + |v| + |w|)
  EXPECT_NEAR(evo.stable_dt(), 0.5 * h / 1.5, 1e-12);
  evo.advance_to(0.3);
  const RadiusStats s = radius_stats(zero_crossings(phi), Vec3(0.1, 0.15, 0.0));
  EXPECT_NEAR(s.mean, 0.3, 0.02 * h);
  EXPECT_LT(s.rms_deviation, 0.05 * h);
  EXPECT_NEAR(enclosed_volume(phi), sphere.volume(), 0.01 * sphere.volume());
}

TEST(Evolution, TimeStepRules) {
  const double h = 1.0 / 16;
  const SphereShape sphere(Vec3(0.0), 0.5, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.75), 3.0, sphere);
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 2.0;
  Evolution parabolic(phi, opt);
  EXPECT_NEAR(parabolic.stable_dt(), 0.5 * h * h / (2 * 3 * 2.0), 1e-15);
  opt.motion.curvature_coefficient = 0.0;
  opt.motion.normal_speed = -4.0;
  opt.cfl = 0.25;
  Evolution hyperbolic(phi, opt);
  EXPECT_NEAR(hyperbolic.stable_dt(), 0.25 * h / 4.0, 1e-15);
  opt.motion.curvature_coefficient = 1.0;
  Evolution both(phi, opt);
  EXPECT_NEAR(both.stable_dt(), 0.25 / (4.0 / h + 6.0 / (h * h)), 1e-15);
  opt.max_dt = 1e-5;
  EXPECT_EQ(Evolution(phi, opt).stable_dt(), 1e-5);
  EvolutionOptions none;
  EXPECT_THROW((void)Evolution(phi, none).stable_dt(), levelset::Error);
  EvolutionOptions bad;
  bad.cfl = 0.0;
  EXPECT_THROW(Evolution(phi, bad), levelset::Error);
  bad.cfl = 0.5;
  bad.motion.curvature_coefficient = -1.0;
  EXPECT_THROW(Evolution(phi, bad), levelset::Error);
}

namespace {
/// Runs `evolve` (options -> evolved level set) on 1 and on 2 threads and expects the same
/// blocks and values bit for bit.
template <typename Evolve>
void expect_independent_of_the_thread_count(Evolve evolve) {
  set_thread_count(1);
  const LevelSet one = evolve();
  set_thread_count(2);
  const LevelSet two = evolve();
  set_thread_count(0);
  EXPECT_EQ(one.block_count(), two.block_count());
  EXPECT_EQ(one.grid().table(), two.grid().table());
  EXPECT_EQ(one.grid().values(), two.grid().values());
}

/// 12 topology-preserving steps of a dumbbell (h = 1/16) under `opt`, band half-width `band`.
LevelSet evolve_dumbbell(const EvolutionOptions& opt, double band) {
  const double h = 1.0 / 16;
  const DumbbellShape shape(Vec3(0.0), 0.3, 0.25, 0.1, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.75), band, shape);
  Evolution evo(phi, opt);
  for (int i = 0; i < 12; ++i) evo.step();
  return phi;
}
} // namespace

TEST(Evolution, ResultsDoNotDependOnTheThreadCount) {
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.motion.normal_speed = 0.1;
  opt.motion.velocity = [](const Vec3& p, double t) { return Vec3(-p.y, p.x, t); };
  opt.accuracy = Accuracy::VeryHigh;
  opt.preserve_topology = true;
  opt.reinit_every = 3;
  expect_independent_of_the_thread_count([&] { return evolve_dumbbell(opt, 3.0); });
}

TEST(Evolution, LocalReinitialisationDoesNotDependOnTheThreadCount) {
  // on demand, block by block (the front moves a voxel at different steps in different blocks)
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.preserve_topology = true;
  opt.reinit_gradient_tolerance = 0.5;
  expect_independent_of_the_thread_count([&] { return evolve_dumbbell(opt, 3.0); });
}

TEST(Evolution, AFrontAtTheGridsBoundaryStopsTheFlowWithAnError) {
  // A growing sphere on a grid that does not hold it: the step after which the front is
  // within the stencils' reach (3 nodes) of the boundary throws, naming where.
  const double h = 1.0 / 32;
  const SphereShape sphere(Vec3(0.0), 0.3, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.5), 3.0, sphere);
  EvolutionOptions opt;
  opt.motion.normal_speed = 1.0;
  Evolution evo(phi, opt);
  double radius_before = 0.3;
  try {
    for (int s = 0; s < 200; ++s) {
      evo.step();
      radius_before = 0.3 + evo.time();
    }
    ADD_FAILURE() << "the front left the grid unnoticed";
  } catch (const FrontAtBoundary& e) {
    EXPECT_NE(std::string(e.what()).find("grid's boundary"), std::string::npos) << e.what();
  }
  EXPECT_GT(radius_before, 0.5 - 4.5 * h); // not before the front is about to come that close
  EXPECT_LT(radius_before, 0.5 - 3 * h);
}

TEST(Evolution, CurvatureByExtensionDoesNotDependOnTheThreadCount) {
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.curvature_speed = CurvatureSpeed::Extension;
  opt.preserve_topology = true;
  opt.reinit_every = 3;
  expect_independent_of_the_thread_count([&] { return evolve_dumbbell(opt, 4.0); });
}

namespace {
struct DemandRun {
  double error = 0.0; ///< |mean zero-crossing radius - exact|, in voxels
  std::int64_t steps = 0, reinits = 0, thin_reinits = 0;
  std::string validity;
};
/// A sphere (R0 = 0.4, h = 1/32) under speed a - b kappa to t_end with the given triggers.
DemandRun demand_run(double a, double b, double t_end, int reinit_every, double reinit_distance, bool when_thin) {
  const double h = 1.0 / 32, r0 = 0.4;
  const SphereShape sphere(Vec3(0.0), r0, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.75), 3.0, sphere);
  EvolutionOptions opt;
  opt.motion.normal_speed = a;
  opt.motion.curvature_coefficient = b;
  opt.accuracy = b > 0 && a == 0 ? Accuracy::Low : Accuracy::High;
  opt.reinit_every = reinit_every;
  opt.reinit_distance = reinit_distance;
  opt.reinit_when_thin = when_thin;
  Evolution evo(phi, opt);
  evo.advance_to(t_end);
  DemandRun r;
  const double exact = b > 0 ? std::sqrt(r0 * r0 - 4 * b * t_end) : r0 + a * t_end;
  r.error = std::abs(radius_stats(zero_crossings(phi), Vec3(0.0)).mean - exact) / h;
  r.steps = evo.steps();
  r.reinits = evo.stats().reinitializations;
  r.thin_reinits = evo.stats().thin_band_reinitializations;
  r.validity = check_level_set(phi);
  return r;
}
} // namespace

TEST(Evolution, CurvatureFlowReinitialisesOnlyWhenTheFrontHasMovedAVoxel) {
  // R shrinks from 0.4 by ~3 voxels; with reinit_every = 0 the distance bound (which counts
  // the curvature speed b max|kappa| at the front) must trigger a few reinitialisations,
  // far fewer than every 5 steps.
  const double t_end = (0.4 * 0.4 - 0.306 * 0.306) / 4.0;
  const DemandRun demand = demand_run(0.0, 1.0, t_end, 0, 1.0, true);
  const DemandRun every5 = demand_run(0.0, 1.0, t_end, 5, 1.0, true);
  const DemandRun never = demand_run(0.0, 1.0, t_end, 0, 0.0, false);
  EXPECT_EQ(demand.validity, "");
  EXPECT_EQ(never.reinits, 0);
  EXPECT_GE(demand.reinits, 2);
  EXPECT_LE(demand.reinits, demand.steps / 20);
  EXPECT_GE(every5.reinits, every5.steps / 5);
  // At 13 voxels of radius the level sets drift enough between reinitialisations that every
  // 5 steps is more accurate here (at 64 voxels it is the other way round, docs/numerics.md);
  // both stay well below a hundredth of a voxel.
  EXPECT_LT(demand.error, 0.01);
  EXPECT_LT(every5.error, 0.01);
  std::printf("on demand: %lld of %lld steps reinitialised, error %.2e voxel; every 5: %.2e; never: %.2e\n",
              static_cast<long long>(demand.reinits), static_cast<long long>(demand.steps), demand.error,
              every5.error, never.error);
}

namespace {
/// Curvature flow by forward Euler with every reinitialisation trigger off.
EvolutionOptions flow_without_triggers() {
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.accuracy = Accuracy::Low;
  opt.reinit_every = 0;
  opt.reinit_distance = 0.0;
  opt.reinit_when_thin = false;
  opt.reinit_gradient_tolerance = 0.0;
  return opt;
}

/// The sphere R = 0.4 at h = 1/32 with every node's value multiplied by factor(position).
template <typename Factor>
LevelSet scaled_sphere(Factor&& factor) {
  const double h = 1.0 / 32;
  const SphereShape sphere(Vec3(0.0), 0.4, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.75), 3.0, sphere);
  SparseGrid<float>& grid = phi.grid();
  for (std::int64_t b = 0; b < grid.block_count(); ++b)
    for (int i = 0; i < kBlockVoxels; ++i) {
      const Index3 n = grid.block_origin(b) + Index3(i % 8, (i / 8) % 8, i / 64);
      grid.block_values(b)[i] *= float(factor(grid.geometry().node_to_world(n)));
    }
  phi.clamp_values();
  phi.update_band();
  return phi;
}
} // namespace

TEST(Evolution, ThinBandTriggersAReinitialisation) {
  // phi = 2.5 x the distance to a sphere: the band (|phi| < 3h) is 1.2 voxels wide on each
  // side, too thin for the stencils. With the count and distance triggers off, the thin-band
  // check must reinitialise at the first step and restore |grad phi| = 1 around the front.
  const double h = 1.0 / 32;
  auto run = [&](bool when_thin, DemandRun& r) {
    auto phi = scaled_sphere([](const Vec3&) { return 2.5; });
    EvolutionOptions opt = flow_without_triggers(); // the drift trigger would fire too (next test)
    opt.reinit_when_thin = when_thin;
    Evolution evo(phi, opt);
    for (int i = 0; i < 3; ++i) evo.step();
    r.reinits = evo.stats().reinitializations;
    r.thin_reinits = evo.stats().thin_band_reinitializations;
    r.validity = check_level_set(phi);
    return gradient_error(phi, 1.5 * h).max_error;
  };
  DemandRun thin, off;
  const double thin_gradient_error = run(true, thin);
  const double off_gradient_error = run(false, off);
  EXPECT_EQ(off.reinits, 0);
  EXPECT_GE(thin.thin_reinits, 1);
  EXPECT_EQ(thin.thin_reinits, thin.reinits);
  EXPECT_EQ(thin.validity, "");
  EXPECT_LT(thin_gradient_error, 0.25 * off_gradient_error); // one 4-iteration reinitialisation
  EXPECT_GT(off_gradient_error, 1.0);
  std::printf("thin-band trigger: %lld reinitialisations, max ||grad phi| - 1| %.3f; without: %.3f\n",
              static_cast<long long>(thin.reinits), thin_gradient_error, off_gradient_error);
}

TEST(Evolution, DriftedLevelSetsAreReinitialisedWhereTheyDrifted) {
  // phi = 1.6 x the distance to a sphere on the side x > 0.25, the distance elsewhere: next
  // to the front there | |grad phi|^2 - 1 | = 1.56. With every other trigger off, the drift
  // trigger reinitialises at the first step the blocks that drifted and their neighbours,
  // restores |grad phi| = 1 there, and leaves the far side as one step without any
  // reinitialisation leaves it.
  const double h = 1.0 / 32;
  struct Run {
    LevelSet phi;
    EvolutionStats stats;
  };
  auto run = [&](double tolerance) {
    auto phi = scaled_sphere([](const Vec3& x) { return x.x > 0.25 ? 1.6 : 1.0; });
    EvolutionOptions opt = flow_without_triggers();
    opt.reinit_gradient_tolerance = tolerance;
    Evolution evo(phi, opt);
    evo.step();
    return Run{std::move(phi), evo.stats()};
  };
  const Run fixed = run(0.5), left = run(0.0);
  EXPECT_EQ(left.stats.reinitializations, 0);
  ASSERT_EQ(fixed.stats.reinitializations, 1);
  EXPECT_LT(fixed.stats.reinitialized_blocks, fixed.phi.block_count() * 3 / 4); // only where it drifted
  EXPECT_EQ(check_level_set(fixed.phi), "");
  const GridGeometry& g = fixed.phi.geometry();
  double worst_fixed = 0.0, worst_left = 0.0;
  int far_side = 0;
  for (int k = 1; k + 1 < g.dims.z; ++k)
    for (int j = 1; j + 1 < g.dims.y; ++j)
      for (int i = 1; i + 1 < g.dims.x; ++i) {
        const Index3 n(i, j, k);
        const Vec3 x = g.node_to_world(n);
        const auto grad_error = [&](const LevelSet& phi) {
          const double gx = phi.value(n + Index3(1, 0, 0)) - phi.value(n - Index3(1, 0, 0));
          const double gy = phi.value(n + Index3(0, 1, 0)) - phi.value(n - Index3(0, 1, 0));
          const double gz = phi.value(n + Index3(0, 0, 1)) - phi.value(n - Index3(0, 0, 1));
          return std::abs(std::sqrt(gx * gx + gy * gy + gz * gz) / (2 * h) - 1.0);
        };
        if (x.x > 0.28 && std::abs(fixed.phi.value(n)) < h && std::abs(left.phi.value(n)) < h) {
          worst_fixed = std::max(worst_fixed, grad_error(fixed.phi));
          worst_left = std::max(worst_left, grad_error(left.phi));
        }
        if (x.x < -0.1) { // two blocks away from the drift: no reinitialisation reached them
          ++far_side;
          EXPECT_EQ(fixed.phi.value(n), left.phi.value(n)) << i << " " << j << " " << k;
        }
      }
  EXPECT_GT(far_side, 1000);
  EXPECT_GT(worst_left, 0.5);
  EXPECT_LT(worst_fixed, 0.1);
  std::printf("drift trigger: %lld of %lld blocks reinitialised; max ||grad phi| - 1| at the front %.3f, "
              "without %.3f\n",
              static_cast<long long>(fixed.stats.reinitialized_blocks), static_cast<long long>(fixed.phi.block_count()),
              worst_fixed, worst_left);
}

namespace {
struct RecordingObserver : StepObserver {
  std::vector<int> stages;
  std::vector<double> dts, stage_values, end_times;
  int ends = 0;
  void on_stage(const FieldSampler& field, double dt, int stage, int count) override {
    stages.push_back(stage * 10 + count);
    dts.push_back(dt);
    stage_values.push_back(field.value(Vec3(0.4, 0.0, 0.0)));
  }
  void on_step_end(const FieldSampler& field, double time, int step) override {
    ++ends;
    EXPECT_EQ(step, ends);
    end_times.push_back(time);
    (void)field;
  }
};
} // namespace

TEST(Evolution, ObserverSeesEveryStageWithItsInputLevel) {
  const double h = 1.0 / 16;
  const SphereShape sphere(Vec3(0.0), 0.4, h);
  for (Accuracy acc : kAllAccuracies) {
    auto phi = LevelSet::from_source(centred_grid(h, 0.75), 3.0, sphere);
    EvolutionOptions opt;
    opt.motion.normal_speed = 1.0;
    opt.accuracy = acc;
    Evolution evo(phi, opt);
    RecordingObserver obs;
    const double dt = evo.step(&obs);
    evo.step(&obs);
    const int n = stage_count(time_scheme(acc));
    ASSERT_EQ(int(obs.stages.size()), 2 * n);
    for (int s = 0; s < n; ++s) EXPECT_EQ(obs.stages[std::size_t(s)], s * 10 + n);
    EXPECT_EQ(obs.dts[0], dt);
    // stage 0 sees phi^n: the point on the initial sphere has phi ~ 0
    EXPECT_NEAR(obs.stage_values[0], 0.0, 1e-3);
    // the next stage sees the Euler-advanced level: phi(p) ~ -a dt
    if (n > 1) {
      EXPECT_NEAR(obs.stage_values[1], -dt, 0.1 * dt);
    }
    ASSERT_EQ(obs.ends, 2);
    EXPECT_NEAR(obs.end_times[1], evo.time(), 1e-15);
    EXPECT_EQ(evo.steps(), 2);
    EXPECT_GT(evo.active_voxel_count(), 0);
    // velocity of the sampler: a n
    const Vec3 v = evo.sampler().velocity(Vec3(0.0, 0.4 + 2 * dt, 0.0));
    EXPECT_NEAR(v.y, 1.0, 1e-3);
  }
}

TEST(Evolution, AccuracyNamesRoundTrip) {
  for (Accuracy acc : kAllAccuracies) EXPECT_EQ(accuracy_from_string(to_string(acc)), acc);
  EXPECT_EQ(accuracy_from_string("very_high"), Accuracy::VeryHigh);
  EXPECT_THROW((void)accuracy_from_string("ultra"), levelset::Error);
  EXPECT_EQ(std::string(display_name(Accuracy::High)), "High (TVD-RK2 + ENO3)");
}
