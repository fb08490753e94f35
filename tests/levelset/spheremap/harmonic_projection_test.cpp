// Harmonic projection: a sphere maps to itself, a horseshoe (not star-shaped) maps without a
// flipped triangle where radial projection folds it, the same result on any thread count, and
// the pipeline's fallback to it.
#include "levelset/spheremap/harmonic_projection.h"
#include "levelset/base/error.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/base/parallel.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::surfelgraph;
using namespace levelset::spheremap;

namespace {

using mapping_test::angle_between;

std::size_t flipped_triangles(const mapping_test::MeshedModel& m, const std::vector<Vec3>& directions) {
  TriangleMesh mesh{m.surfels.positions, m.triangles};
  return measure_mesh_quality(mesh, m.surfels.normals, directions).flipped;
}

} // namespace

// Concentric spheres: u = (1/R - 1/r) / (1/R - 1/R_out) is radial, so every surfel keeps its own
// direction. What is left is the surfel discs' zero set, bumpy at the surfel spacing, that the
// field lines start from: worst 8.5e-3 rad, mean 2.2e-3 with 3000 surfels at every resolution
// from 32 to 128 cells; 2.9e-3 and 4.9e-4 with 30000.
TEST(HarmonicProjection, SphereMapsToItself) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(3000, 2.0);
  HarmonicOptions o;
  o.resolution = 64;
  HarmonicStats stats;
  const std::vector<Vec3> d = harmonic_directions(m.positions, m.normals, m.radii, Vec3(0.0), o, nullptr, &stats);
  ASSERT_EQ(d.size(), m.size());
  double worst = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double error = angle_between(d[i], m.positions[i]);
    worst = std::max(worst, error);
    sum += error;
  }
  EXPECT_LT(worst, 1.2e-2);
  EXPECT_LT(sum / double(m.size()), 3e-3);
  EXPECT_EQ(stats.stalled, 0u);
  EXPECT_GT(stats.iterations, 0);
  EXPECT_LE(stats.relative_residual, o.tolerance);
  EXPECT_GT(stats.unknowns, 0u);
}

TEST(HarmonicProjection, HorseshoeMapsWithoutFlipsWhereRadialFolds) {
  const mapping_test::MeshedModel m = mapping_test::horseshoe(1.2);
  const TrackedSurface surface{m.surfels.positions, m.surfels.normals, m.surfels.radii};
  ASSERT_LT(star_shaped_fraction(surface, centroid(surface.positions)), 0.7);
  ParameterizationOptions o;
  o.projection = SphereProjection::Radial;
  EXPECT_GT(flipped_triangles(m, parameterize(surface, o).directions), 1000u);
  o.projection = SphereProjection::Harmonic;
  o.harmonic.resolution = 96;
  ProjectionStats stats;
  const Parameterization p = parameterize(surface, o, nullptr, &stats);
  EXPECT_EQ(p.projection, SphereProjection::Harmonic);
  EXPECT_EQ(flipped_triangles(m, p.directions), 0u);
  EXPECT_EQ(stats.harmonic.stalled, 0u);
}

TEST(HarmonicProjection, SameDirectionsOnAnyThreadCount) {
  const mapping_test::MeshedModel m = mapping_test::horseshoe(1.2, 30, 24);
  HarmonicOptions o;
  o.resolution = 48;
  const int threads = thread_count();
  set_thread_count(1);
  const auto one = harmonic_directions(m.surfels.positions, m.surfels.normals, m.surfels.radii, Vec3(0.1, 0, 0), o);
  set_thread_count(2);
  const auto two = harmonic_directions(m.surfels.positions, m.surfels.normals, m.surfels.radii, Vec3(0.1, 0, 0), o);
  set_thread_count(threads);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i], two[i]) << i;
}

TEST(HarmonicProjection, RejectsBadInputAndCancels) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(200);
  EXPECT_THROW((void)harmonic_directions({}, {}, {}, Vec3(0.0)), levelset::Error);
  EXPECT_THROW((void)harmonic_directions(m.positions, m.normals, {}, Vec3(0.0)), levelset::Error);
  HarmonicOptions coarse;
  coarse.resolution = 4;
  EXPECT_THROW((void)harmonic_directions(m.positions, m.normals, m.radii, Vec3(0.0), coarse), levelset::Error);
  HarmonicOptions huge; // a dense grid of ~9 GB and more is refused before anything is allocated
  huge.resolution = HarmonicOptions::kMaxResolution + 1;
  EXPECT_THROW((void)harmonic_directions(m.positions, m.normals, m.radii, Vec3(0.0), huge), levelset::Error);
  HarmonicOptions tight;
  tight.resolution = 32;
  tight.max_iterations = 3;
  EXPECT_THROW((void)harmonic_directions(m.positions, m.normals, m.radii, Vec3(0.0), tight), levelset::Error);
  struct Cancel : Interrupter {
    bool was_interrupted(double) override { return true; }
  } cancel;
  HarmonicOptions small;
  small.resolution = 32;
  EXPECT_THROW((void)harmonic_directions(m.positions, m.normals, m.radii, Vec3(0.0), small, &cancel), Cancelled);
}

// The pipeline keeps the harmonic result when the chosen projection folds and the field lines do
// not, and skips a fallback that fails.
TEST(HarmonicProjection, PipelineFallsBackWhenRadialProjectionFolds) {
  const mapping_test::MeshedModel m = mapping_test::horseshoe(1.2);
  PipelineOptions o;
  o.first = FirstEvolution::None;
  o.sphere.projection = SphereProjection::Radial;
  o.sphere.harmonic.resolution = 96;
  o.repair_folds = false;
  o.fallbacks = {SphereProjection::Harmonic};
  const ModelParameterization r = parameterize_model(m.surfels, o);
  ASSERT_EQ(r.fallbacks.size(), 1u);
  EXPECT_EQ(r.fallbacks[0].projection, SphereProjection::Harmonic);
  EXPECT_TRUE(r.fallbacks[0].kept);
  EXPECT_EQ(r.fallbacks[0].folded, 0u);
  EXPECT_EQ(r.param.projection, SphereProjection::Harmonic);
  ASSERT_TRUE(r.harmonic.has_value());
  EXPECT_EQ(flipped_triangles(m, r.param.directions), 0u);

  // A fallback that fails (here CG stopped after one iteration) is recorded and skipped:
  // the run keeps the chosen projection's result instead of failing.
  PipelineOptions failing = o;
  failing.sphere.harmonic.max_iterations = 1;
  const ModelParameterization kept_radial = parameterize_model(m.surfels, failing);
  ASSERT_EQ(kept_radial.fallbacks.size(), 1u);
  EXPECT_FALSE(kept_radial.fallbacks[0].kept);
  EXPECT_NE(kept_radial.fallbacks[0].error.find("did not converge"), std::string::npos) << kept_radial.fallbacks[0].error;
  EXPECT_EQ(kept_radial.param.projection, SphereProjection::Radial);
  EXPECT_EQ(kept_radial.param.directions.size(), m.surfels.size());

  o.fallbacks.clear();
  const ModelParameterization radial = parameterize_model(m.surfels, o);
  EXPECT_TRUE(radial.fallbacks.empty());
  EXPECT_EQ(radial.param.projection, SphereProjection::Radial);
  EXPECT_GT(flipped_triangles(m, radial.param.directions), 1000u);
}
