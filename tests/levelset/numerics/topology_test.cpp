// Topology preservation: the simple-point test, and curvature flow of shapes whose
// topology would change (a dumbbell's neck pinching off) or whose concave parts must
// vanish (3D star, dumbbell) without splitting or merging.
#include "support/test_grids.h"
#include "support/analytic_shapes.h"
#include "levelset/numerics/diagnostics.h"
#include "levelset/numerics/evolution.h"
#include "levelset/numerics/topology.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace levelset;
using namespace levelset::numerics;
using namespace levelset::testing;
using levelset::test::centred_grid;

namespace {

Neighborhood27 bit(int dx, int dy, int dz) { return 1u << neighbor_index(dx, dy, dz); }

} // namespace

TEST(Topology, SimplePointClassification) {
  // isolated point: removing it deletes a component
  EXPECT_EQ(topological_number_foreground(0), 0);
  EXPECT_FALSE(is_simple_point(0));
  // end of a line: simple
  EXPECT_TRUE(is_simple_point(bit(-1, 0, 0)));
  // middle of a line: removing it splits the line (T26 = 2)
  EXPECT_EQ(topological_number_foreground(bit(-1, 0, 0) | bit(1, 0, 0)), 2);
  EXPECT_FALSE(is_simple_point(bit(-1, 0, 0) | bit(1, 0, 0)));
  // diagonal neighbours are 26-connected: one component
  EXPECT_TRUE(is_simple_point(bit(-1, -1, -1)));
  // a point on a flat face of a half space (z <= 0 filled): simple
  Neighborhood27 half = 0;
  for (int dz = -1; dz <= 0; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dx || dy || dz) half |= bit(dx, dy, dz);
  EXPECT_TRUE(is_simple_point(half));
  // interior point (all 26 foreground): removing it makes a cavity (T6 background = 0)
  const Neighborhood27 full = ((1u << 27) - 1) & ~bit(0, 0, 0);
  EXPECT_EQ(topological_number_background(full), 0);
  EXPECT_FALSE(is_simple_point(full));
  // a ring around the centre in the z = 0 plane: filling the centre closes a tunnel
  Neighborhood27 ring = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx || dy) ring |= bit(dx, dy, 0);
  EXPECT_EQ(topological_number_background(ring), 2); // above and below
  EXPECT_FALSE(is_simple_point(ring));
}

namespace {

struct FlowResult {
  int inside_components, outside_components;
  double min_kappa;
  std::int64_t steps, rejections;
};

FlowResult curvature_flow(const SdfSource& shape, double h, bool preserve, double t_end, bool until_convex) {
  auto phi = LevelSet::from_source(centred_grid(h, 0.8), 3.0, shape);
  EXPECT_EQ(count_components(phi, true), 1);
  double k0min = 0.0, k0max = 0.0;
  interface_curvature_range(phi, k0min, k0max);
  EXPECT_LT(k0min, 0.0); // every test shape starts with concave parts
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.accuracy = Accuracy::High;
  opt.preserve_topology = preserve;
  Evolution evo(phi, opt);
  double kmin = -1.0, kmax = 0.0;
  while (evo.time() < t_end) {
    evo.step();
    if (until_convex && evo.steps() % 10 == 0) {
      interface_curvature_range(phi, kmin, kmax);
      if (kmin >= 0.0) break;
    }
  }
  interface_curvature_range(phi, kmin, kmax);
  return {count_components(phi, true), count_components(phi, false), kmin, evo.steps(),
          evo.stats().topology_rejections};
}

} // namespace

TEST(Topology, DumbbellNeckPinchesOffWithoutAndStaysConnectedWithPreservation) {
  const double h = 1.0 / 32;
  // neck radius 0.07: a cylinder of radius r vanishes at t = r^2 / 2 = 0.00245; the balls live to R^2/4
  const DumbbellShape dumbbell(Vec3(0.0), 0.4, 0.28, 0.07, h);
  const double t_end = 0.006;
  const FlowResult free = curvature_flow(dumbbell, h, false, t_end, false);
  const FlowResult kept = curvature_flow(dumbbell, h, true, t_end, false);
  std::printf("dumbbell: free flow %d inside components, preserved %d (%lld sign changes refused)\n",
              free.inside_components, kept.inside_components, static_cast<long long>(kept.rejections));
  EXPECT_EQ(free.inside_components, 2); // the reference run shows the pinch really happens
  EXPECT_EQ(kept.inside_components, 1);
  EXPECT_EQ(kept.outside_components, 1);
  EXPECT_GT(kept.rejections, 0);
}

TEST(Topology, StarAndDumbbellBecomeConvexWithoutChangingTopology) {
  const double h = 1.0 / 32;
  const StarShape star(Vec3(0.0), 0.3, 0.14, 0.62, h);
  const DumbbellShape dumbbell(Vec3(0.0), 0.25, 0.3, 0.18, h);
  for (const AnalyticShape* shape : {static_cast<const AnalyticShape*>(&star), static_cast<const AnalyticShape*>(&dumbbell)}) {
    const FlowResult r = curvature_flow(*shape, h, true, 0.05, true);
    std::printf("convexified after %lld steps: min kappa %.3f, components in/out %d/%d\n",
                static_cast<long long>(r.steps), r.min_kappa, r.inside_components, r.outside_components);
    EXPECT_GE(r.min_kappa, 0.0);
    EXPECT_EQ(r.inside_components, 1);
    EXPECT_EQ(r.outside_components, 1);
  }
}

TEST(Topology, TorusKeepsItsHole) {
  // a fat torus under curvature flow would close its hole; with preservation it stays genus 1
  const double h = 1.0 / 32;
  const TorusShape torus(Vec3(0.0), 0.3, 0.2, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.8), 3.0, torus);
  EvolutionOptions opt;
  opt.motion.normal_speed = 1.0; // grow by 0.15: the hole (radius 0.1) would close at t = 0.1
  opt.preserve_topology = true;
  Evolution evo(phi, opt);
  evo.advance_to(0.15);
  EXPECT_EQ(count_components(phi, true), 1);
  EXPECT_EQ(count_components(phi, false), 1);
  // the hole is kept open along the axis: some outside node on the z axis
  const Index3 centre = phi.geometry().dims / 2;
  EXPECT_GT(phi.value(centre), 0.0f);
  EXPECT_GT(evo.stats().topology_rejections, 0);
  // without preservation the hole closes: genus 0, so the inside has no tunnel and the centre is inside
  auto free_phi = LevelSet::from_source(centred_grid(h, 0.8), 3.0, torus);
  opt.preserve_topology = false;
  Evolution free_evo(free_phi, opt);
  free_evo.advance_to(0.15);
  EXPECT_LT(free_phi.value(centre), 0.0f);
}
