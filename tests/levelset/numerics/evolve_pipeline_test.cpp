// The evolve pipeline end to end (SurfelSdf -> LevelSet -> Evolution + SurfelTracker):
// analytic radius laws on a sphere, and the star / a dumbbell evolving to mean-convexity
// without topology change, every surfel kept, on the surface and distinct.
#include "levelset/base/parallel.h"
#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/base/error.h"
#include "support/analytic_shapes.h"
#include "support/test_grids.h"

#include "support/xyzn_test_io.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace levelset::numerics {
using namespace levelset::testing;
namespace {

using Sample = testing::XyznModel;
using testing::fibonacci_sphere;

// A dumbbell revolved about x: balls of radius R at +-d joined by a neck of radius rn,
// profile r(x) = (r_ball(x)^8 + r_neck(x)^8)^(1/8) (a smooth union). Curvature flow pinches
// the neck off unless topology is preserved.
Sample dumbbell(double R, double d, double rn, double spacing) {
  Sample s;
  const auto profile = [&](double x) {
    const double q = R * R - (std::abs(x) - d) * (std::abs(x) - d);
    const double ball = q > 0.0 ? std::sqrt(q) : 0.0;
    const double neck = std::abs(x) <= d ? rn : 0.0;
    return std::pow(std::pow(ball, 8.0) + std::pow(neck, 8.0), 0.125);
  };
  const double x_end = d + R;
  // Profile points at (about) equal arc length, then rings of about equal spacing.
  const int fine = 40000;
  double arc = 0.0, next = 0.5 * spacing, px = -x_end, pr = 0.0;
  for (int i = 1; i < fine; ++i) {
    const double x = -x_end + 2.0 * x_end * i / fine;
    const double r = profile(x);
    arc += std::hypot(x - px, r - pr);
    px = x;
    pr = r;
    if (arc < next) continue;
    next += spacing;
    const double e = 1e-6;
    const double slope = (profile(x + e) - profile(x - e)) / (2.0 * e);
    const int ring = std::max(3, int(std::round(2.0 * std::numbers::pi * r / spacing)));
    for (int k = 0; k < ring; ++k) {
      const double t = 2.0 * std::numbers::pi * (k + 0.5 * (i % 2)) / ring;
      s.positions.push_back(Vec3(x, r * std::cos(t), r * std::sin(t)));
      s.normals.push_back(glm::normalize(Vec3(-slope, std::cos(t), std::sin(t))));
      s.radii.push_back(1.4 * spacing);
    }
  }
  return s;
}

double mean_radius(const std::vector<Vec3>& points) {
  double sum = 0.0;
  for (const Vec3& p : points) sum += glm::length(p);
  return sum / double(points.size());
}

/// Euler characteristic and component count of the inside (phi < 0) node set, seen as a
/// cubical complex (nodes, unit edges, squares and cubes all of whose corners are inside).
struct InsideTopology {
  std::int64_t euler = 0;
  int components = 0;
};

InsideTopology inside_topology(const LevelSet& ls) {
  const GridGeometry& g = ls.geometry();
  const auto in = [&](int i, int j, int k) { return g.contains({i, j, k}) && ls.value({i, j, k}) < 0.0f; };
  InsideTopology t;
  std::int64_t v = 0, e = 0, f = 0, c = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        if (!in(i, j, k)) continue;
        ++v;
        e += in(i + 1, j, k) + in(i, j + 1, k) + in(i, j, k + 1);
        f += (in(i + 1, j, k) && in(i, j + 1, k) && in(i + 1, j + 1, k)) +
             (in(i + 1, j, k) && in(i, j, k + 1) && in(i + 1, j, k + 1)) +
             (in(i, j + 1, k) && in(i, j, k + 1) && in(i, j + 1, k + 1));
        bool cube = true;
        for (int q = 1; q < 8 && cube; ++q) cube = in(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1));
        c += cube;
      }
  t.euler = v - e + f - c;
  // components by flood fill (6-connectivity, matching the edges above)
  std::vector<char> seen(std::size_t(g.node_count()), 0);
  const auto id = [&](int i, int j, int k) {
    return std::size_t(i) + std::size_t(g.dims.x) * (std::size_t(j) + std::size_t(g.dims.y) * std::size_t(k));
  };
  std::vector<Index3> stack;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        if (!in(i, j, k) || seen[id(i, j, k)]) continue;
        ++t.components;
        stack.push_back({i, j, k});
        seen[id(i, j, k)] = 1;
        while (!stack.empty()) {
          const Index3 p = stack.back();
          stack.pop_back();
          for (int a = 0; a < 6; ++a) {
            Index3 q = p;
            q[a / 2] += (a % 2 == 0) ? 1 : -1;
            if (in(q.x, q.y, q.z) && !seen[id(q.x, q.y, q.z)]) {
              seen[id(q.x, q.y, q.z)] = 1;
              stack.push_back(q);
            }
          }
        }
      }
  return t;
}

/// The invariants every evolved model must satisfy.
void expect_tracked_surface(const EvolveResult& r, std::size_t surfels) {
  ASSERT_TRUE(r.level_set.has_value());
  const auto field = r.level_set->sampler();
  const double h = r.level_set->geometry().spacing;
  ASSERT_EQ(r.positions.size(), surfels);
  ASSERT_EQ(r.normals.size(), surfels);
  ASSERT_EQ(r.curvatures.size(), surfels);
  EXPECT_EQ(r.stats.surfels_in, surfels);
  EXPECT_EQ(r.stats.surfels_out, surfels);
  int off_surface = 0;
  for (const Vec3& p : r.positions)
    if (!(std::abs(field.value(p)) < 0.1 * h)) ++off_surface;
  EXPECT_EQ(off_surface, 0);
  EXPECT_LT(r.stats.max_residual, 0.1);
  EXPECT_TRUE(find_coincident(r.positions, 1e-6 * h).empty());
  EXPECT_EQ(r.stats.coincident_pairs, 0u);
  for (const Vec3& n : r.normals) EXPECT_NEAR(glm::length(n), 1.0, 1e-9);
}

TEST(EvolvePipeline, ShrinkingSphereFollowsCurvatureFlowLaw) {
  const Sample s = fibonacci_sphere(600, 1.0);
  EvolveOptions o;
  o.grid.voxel_size = 0.1;
  o.stop = StopCriterion::Time;
  o.stop_time = 0.0475; // R = sqrt(1 - 4 * 0.0475) = 0.9
  const EvolveResult r = evolve_surfels(s.positions, s.normals, s.radii, o);
  EXPECT_NEAR(r.stats.time, 0.0475, 1e-9);
  EXPECT_GT(r.stats.steps, 10);
  EXPECT_TRUE(r.stats.stop_reached);
  const double expected = std::sqrt(1.0 - 4.0 * 0.0475);
  EXPECT_NEAR(mean_radius(r.positions), expected, 0.1 * o.grid.voxel_size);
  expect_tracked_surface(r, s.positions.size());
  // curvature at the tracked surfels is that of the sphere: 2 / R
  for (double k : r.curvatures) EXPECT_NEAR(k, 2.0 / expected, 0.1 * (2.0 / expected));
}

// The issue's "measured both on the zero level set and on the mean radius of the tracked
// surfels": surfels on an exact sphere R0 = 1, the exact SDF on a 5-voxel band (so the
// curvature flow runs by the extension), reinitialised on demand, to t = 0.02. The surfels
// sit on the zero set of the trilinear interpolant of phi, which lies O(h^2) off the front
// (about h^2 / 4R): measured -7.0e-4 -> -1.7e-4 (order 2.03) to t = 0.04, the front itself
// within 1e-5.
TEST(EvolvePipeline, TrackedSurfelsFollowTheShrinkingSphereAtSecondOrder) {
  const double t = 0.02, exact = std::sqrt(1.0 - 4.0 * t);
  double errors[2] = {0.0, 0.0};
  int level = 0;
  for (const double h : {1.0 / 16, 1.0 / 32}) {
    LevelSet phi = LevelSet::from_source(levelset::test::centred_grid(h, 1.25), 5.0, SphereShape(Vec3(0.0), 1.0, h));
    const Sample s = fibonacci_sphere(500, 1.0);
    std::vector<TrackedSurfel> surfels;
    for (const Vec3& p : s.positions)
      surfels.push_back({p, p, Index3(glm::floor(phi.geometry().world_to_index(p))), glm::normalize(p)});
    EvolveOptions o;
    o.stop = StopCriterion::Time;
    o.stop_time = t;
    o.evolution.reinit_every = 0;
    o.evolution.curvature_speed = CurvatureSpeed::Extension;
    const EvolveResult r = continue_evolution(std::move(phi), std::move(surfels), 0, 0.0, o);
    ASSERT_EQ(r.positions.size(), s.positions.size());
    EXPECT_EQ(r.stats.unconverged, 0u);
    errors[level++] = mean_radius(r.positions) - exact;
  }
  const double order = std::log2(std::abs(errors[0]) / std::abs(errors[1]));
  std::printf("tracked surfels: mean radius error %.3e -> %.3e, order %.2f\n", errors[0], errors[1], order);
  EXPECT_GT(order, 1.6);
  EXPECT_LT(std::abs(errors[1]), 0.01 / 32); // the trilinear zero set: O(h^2)
}

TEST(EvolvePipeline, NormalMotionFollowsLinearLaw) {
  // The grid grows with the motion's reach (speed x time: R 1 -> 1.5, 5 voxels beyond the
  // bounding sphere), with the band's width to spare beyond it.
  const Sample s = fibonacci_sphere(600, 1.0);
  EvolveOptions o;
  o.grid.voxel_size = 0.1;
  o.evolution.motion.curvature_coefficient = 0.0;
  o.evolution.motion.normal_speed = 1.0;
  o.stop = StopCriterion::Time;
  o.stop_time = 0.5;
  const EvolveResult r = evolve_surfels(s.positions, s.normals, s.radii, o);
  EXPECT_NEAR(mean_radius(r.positions), 1.5, 0.1 * o.grid.voxel_size);
  expect_tracked_surface(r, s.positions.size());
  const GridGeometry& g = r.stats.grid;
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(g.origin[a], -1.5 - 4 * o.grid.voxel_size);
    EXPECT_GE(g.max_corner()[a], 1.5 + 4 * o.grid.voxel_size);
  }
  // Without the time known beforehand the grid only holds the input, and the flow stops
  // with an error once the front gets to the boundary, not with a wrong answer: here the
  // sphere drifts along x, star-shaped about a far centre never.
  o.evolution.motion.normal_speed = 0.0;
  o.evolution.motion.velocity = [](const Vec3&, double) { return Vec3(1.0, 0.0, 0.0); };
  o.stop = StopCriterion::StarShaped;
  o.star_center = Vec3(0.0, 5.0, 0.0);
  o.max_steps = 400;
  try {
    (void)evolve_surfels(s.positions, s.normals, s.radii, o);
    ADD_FAILURE() << "the front left the grid unnoticed";
  } catch (const FrontAtBoundary& e) {
    EXPECT_NE(std::string(e.what()).find("grid's boundary"), std::string::npos) << e.what();
  }
}

TEST(EvolvePipeline, ResultsDoNotDependOnTheThreadCount) {
  // The star at a coarse grid: curvature flow with topology preservation, on-demand local
  // reinitialisation, projection, reseating and pair separation (its surfels crowd at the
  // tips) give the same bytes on 1 and on 2 threads.
  const Sample model = testing::load_xyzn(testing::test_model("star"));
  EvolveOptions o;
  o.grid.voxel_size = 1.0 / 32;
  o.stop = StopCriterion::Steps;
  o.stop_steps = 60;
  o.evolution.threads = 1;
  const EvolveResult one = evolve_surfels(model.positions, model.normals, model.radii, o);
  o.evolution.threads = 2;
  const EvolveResult two = evolve_surfels(model.positions, model.normals, model.radii, o);
  set_thread_count(0);
  ASSERT_EQ(one.positions.size(), two.positions.size());
  EXPECT_GT(one.stats.reinitializations, 0);
  for (std::size_t i = 0; i < one.positions.size(); ++i) {
    ASSERT_EQ(one.positions[i], two.positions[i]) << "surfel " << i;
    ASSERT_EQ(one.normals[i], two.normals[i]) << "surfel " << i;
  }
  EXPECT_EQ(one.stats.separated_pairs, two.stats.separated_pairs);
  EXPECT_EQ(one.stats.topology_rejections, two.stats.topology_rejections);
  EXPECT_EQ(one.level_set->grid().values(), two.level_set->grid().values());
  std::printf("1 and 2 threads alike: %zu surfels, %zu pairs separated, %lld reinitialisations\n",
              one.positions.size(), one.stats.separated_pairs, static_cast<long long>(one.stats.reinitializations));
}

TEST(EvolvePipeline, StepsCriterionAndStarShapedCriterion) {
  const Sample s = fibonacci_sphere(800, 1.0);
  EvolveOptions o;
  o.grid.voxel_size = 0.1;
  o.stop = StopCriterion::Steps;
  o.stop_steps = 7;
  EvolveResult r = evolve_surfels(s.positions, s.normals, s.radii, o);
  EXPECT_EQ(r.stats.steps, 7);
  // A sphere is star-shaped and mean-convex already: no step is needed.
  o.stop = StopCriterion::StarShaped;
  r = evolve_surfels(s.positions, s.normals, s.radii, o);
  EXPECT_EQ(r.stats.steps, 0);
  EXPECT_DOUBLE_EQ(r.stats.star_fraction, 1.0);
  o.stop = StopCriterion::NonnegativeCurvature;
  r = evolve_surfels(s.positions, s.normals, s.radii, o);
  EXPECT_EQ(r.stats.steps, 0);
  EXPECT_GT(r.stats.min_curvature, 0.0);
}

TEST(EvolvePipeline, StarEvolvesToNonnegativeCurvatureKeepingTopology) {
  const auto model = testing::load_xyzn(testing::test_model("star"));
  ASSERT_EQ(model.positions.size(), 12290u);
  EvolveOptions o;
  o.grid.voxel_size = 1.0 / 32.0;
  const EvolveResult r = evolve_surfels(model.positions, model.normals, model.radii, o);
  EXPECT_TRUE(r.stats.stop_reached);
  EXPECT_GT(r.stats.steps, 0);
  const double h = r.level_set->geometry().spacing;
  for (double k : r.curvatures) EXPECT_GE(k, -o.curvature_tolerance / h);
  expect_tracked_surface(r, model.positions.size());
  const InsideTopology t = inside_topology(*r.level_set);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.euler, 1); // a solid ball
}

TEST(EvolvePipeline, DumbbellEvolvesToNonnegativeCurvatureWithoutPinching) {
  const Sample s = dumbbell(0.6, 0.9, 0.12, 0.05); // neck: 6 voxels across
  EvolveOptions o;
  o.grid.voxel_size = 0.04;
  const EvolveResult r = evolve_surfels(s.positions, s.normals, s.radii, o);
  EXPECT_TRUE(r.stats.stop_reached);
  EXPECT_GT(r.stats.steps, 0);
  std::printf("dumbbell: %zu surfels, %lld steps, %lld topology rejections\n", s.positions.size(),
              (long long)r.stats.steps, (long long)r.stats.topology_rejections);
  expect_tracked_surface(r, s.positions.size());
  const InsideTopology t = inside_topology(*r.level_set);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.euler, 1);
}

// Camel's legs are held by the topology constraint as thin strands that retract along their
// axis faster than their surfels move (those move across it): without reseating, the
// surface leaves them behind, beyond the band; with it (the default) every surfel stays on it.
TEST(EvolvePipeline, CamelLegSurfelsStayOnTheSurface) {
  const auto model = testing::load_xyzn(testing::test_model("camel"));
  EvolveOptions o; // the default grid (170^3): coarser ones do not resolve the legs to begin with
  o.stop = StopCriterion::Steps;
  o.stop_steps = 60;
  o.evolution.reinit_every = 5; // as surfeltex evolve
  auto off_by_more_than = [&](const EvolveResult& r, double voxels) {
    const auto field = r.level_set->sampler();
    const double h = r.level_set->geometry().spacing;
    std::size_t n = 0;
    for (const TrackedSurfel& t : r.surfels) n += std::abs(field.value(t.position)) > voxels * h ? 1 : 0;
    return n;
  };
  EvolveOptions lost = o;
  lost.tracker.reseat_distance = 0.0;
  const EvolveResult left = evolve_surfels(model.positions, model.normals, model.radii, lost);
  EXPECT_GT(off_by_more_than(left, 1.0), 100u);
  const EvolveResult r = evolve_surfels(model.positions, model.normals, model.radii, o);
  EXPECT_GT(r.stats.reseated_surfels, 0u);
  // Within the reseat distance (0.5 voxel) of phi = 0, all kept and distinct; at this step 45
  // are still between 0.01 and 0.5 voxel (where the legs are held, phi is no distance).
  EXPECT_EQ(off_by_more_than(r, 0.5), 0u);
  EXPECT_LT(off_by_more_than(r, 0.01), 100u);
  EXPECT_EQ(r.stats.surfels_out, model.positions.size());
  EXPECT_EQ(r.stats.coincident_pairs, 0u);
}

TEST(EvolvePipeline, RejectsBadInputAndOptions) {
  const Sample s = fibonacci_sphere(100, 1.0);
  EXPECT_THROW((void)evolve_surfels({}, {}, {}), levelset::Error);
  EXPECT_THROW((void)evolve_surfels(s.positions, std::span<const Vec3>(s.normals).first(5), s.radii),
               levelset::Error);
  EvolveOptions o;
  o.check_every = 0;
  EXPECT_THROW((void)evolve_surfels(s.positions, s.normals, s.radii, o), levelset::Error);
  EXPECT_EQ(stop_criterion_from_string("star-shaped"), StopCriterion::StarShaped);
  EXPECT_STREQ(to_string(StopCriterion::NonnegativeCurvature), "nonnegative-curvature");
  EXPECT_THROW((void)stop_criterion_from_string("forever"), levelset::Error);
}

TEST(EvolvePipeline, UntilCriterionStopsAtMaxStepsWithTheLastState) {
  const auto model = testing::load_xyzn(testing::test_model("star"));
  EvolveOptions o;
  o.grid.voxel_size = 1.0 / 24.0;
  o.max_steps = 2;
  const EvolveResult r = evolve_surfels(model.positions, model.normals, model.radii, o);
  EXPECT_EQ(r.stats.steps, 2);
  EXPECT_FALSE(r.stats.stop_reached);
  EXPECT_EQ(r.stats.stop_reason, "max-steps");
  EXPECT_GT(r.stats.negative_surfels, 0u);
  EXPECT_LT(r.stats.min_curvature, -o.curvature_tolerance / r.stats.grid.spacing);
  EXPECT_EQ(r.positions.size(), model.positions.size());
}

// A fat torus (tube radius 7 voxels, hole radius 1 voxel): its inner rim has the mean
// curvature 1/r - 1/(Rc - r) < 0 and moves into the hole, which closes within a few steps
// under free curvature flow. Topology preservation holds the hole open as a channel a node
// wide, with the rim's curvature at the -1/h clamp and ~740 surfels below the tolerance.
// With a short stall window that plateau is taken for a pin: the run ends as
// "topology-pinned" (every surfel kept, the hole still there) instead of running on. This
// hold is transient, though: the tube thins until its inner rim is convex, and with the
// default window the same run is not cut short but reaches the criterion, hole kept.
Sample torus(double major, double minor, double spacing) {
  Sample s;
  const double pi = std::numbers::pi;
  const int rings = std::max(8, int(std::round(2.0 * pi * minor / spacing)));
  for (int j = 0; j < rings; ++j) {
    const double v = 2.0 * pi * (j + 0.5) / rings;
    const double ring_radius = major + minor * std::cos(v);
    const int count = std::max(6, int(std::round(2.0 * pi * ring_radius / spacing)));
    for (int k = 0; k < count; ++k) {
      const double u = 2.0 * pi * (k + 0.5 * (j % 2)) / count;
      const Vec3 n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
      s.positions.push_back(Vec3(major * std::cos(u), major * std::sin(u), 0.0) + minor * n);
      s.normals.push_back(n);
      s.radii.push_back(1.4 * spacing);
    }
  }
  return s;
}

TEST(EvolvePipeline, HeldHoleEndsAsTopologyPinnedAfterTheStallWindow) {
  const Sample s = torus(0.8, 0.7, 0.05);
  EvolveOptions o;
  o.grid.voxel_size = 0.1;
  o.max_steps = 3000;
  o.stall_steps = 30;
  const EvolveResult r = evolve_surfels(s.positions, s.normals, s.radii, o);
  std::printf("held torus: %zu surfels, %lld steps, %lld topology rejections, min kappa %.3f/h, %zu below\n",
              s.positions.size(), (long long)r.stats.steps, (long long)r.stats.topology_rejections,
              r.stats.min_curvature * r.stats.grid.spacing, r.stats.negative_surfels);
  EXPECT_FALSE(r.stats.stop_reached);
  EXPECT_EQ(r.stats.stop_reason, "topology-pinned");
  EXPECT_GE(r.stats.steps, o.stall_steps);
  EXPECT_LT(r.stats.steps, 3 * o.stall_steps);
  EXPECT_GT(r.stats.topology_rejections, 0);
  EXPECT_GT(r.stats.negative_surfels, 100u);
  EXPECT_LT(r.stats.min_curvature, -0.5 / r.stats.grid.spacing);
  EXPECT_EQ(r.stats.surfels_out, s.positions.size());
  EXPECT_EQ(r.positions.size(), s.positions.size());
  const InsideTopology t = inside_topology(*r.level_set);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.euler, 0); // still a solid torus
  // The default window outlasts this hold: the run goes on and ends by the criterion.
  o.stall_steps = EvolveOptions{}.stall_steps;
  const EvolveResult full = evolve_surfels(s.positions, s.normals, s.radii, o);
  EXPECT_EQ(full.stats.stop_reason, "criterion");
  EXPECT_TRUE(full.stats.stop_reached);
  EXPECT_GT(full.stats.steps, r.stats.steps);
  EXPECT_EQ(inside_topology(*full.level_set).euler, 0);
  // Without topology preservation the hole closes and the flow ends mean-convex, a ball.
  o.evolution.preserve_topology = false;
  const EvolveResult free = evolve_surfels(s.positions, s.normals, s.radii, o);
  EXPECT_EQ(free.stats.stop_reason, "criterion");
  EXPECT_EQ(inside_topology(*free.level_set).euler, 1);
}

} // namespace
} // namespace levelset::numerics
