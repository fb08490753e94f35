// Narrow-band level set: construction from an SDF source, band, sampler, IO.
#include "support/analytic_shapes.h"
#include "levelset/base/error.h"
#include "levelset/numerics/diagnostics.h"
#include "levelset/numerics/level_set.h"
#include "levelset/numerics/topology.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace levelset;
using namespace levelset::numerics;
using namespace levelset::testing;

namespace {
GridGeometry unit_grid(double h, double extent = 1.5) {
  GridGeometry g;
  g.spacing = h;
  g.origin = Vec3(-extent);
  const int n = int(std::lround(2 * extent / h)) + 1;
  g.dims = Index3(n);
  return g;
}
} // namespace

template <typename T>
class LevelSetTyped : public ::testing::Test {};
using ValueTypes = ::testing::Types<float, double>;
TYPED_TEST_SUITE(LevelSetTyped, ValueTypes);

TYPED_TEST(LevelSetTyped, SphereValuesMatchTheSdfInTheBand) {
  const double h = 1.0 / 16;
  const GridGeometry g = unit_grid(h);
  const SphereShape sphere(Vec3(0.1, -0.05, 0.02), 0.8, h);
  const auto phi = LevelSetT<TypeParam>::from_source(g, 3.0, sphere);
  EXPECT_EQ(check_level_set(phi), "");
  double max_err = 0.0;
  std::int64_t band_nodes = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        const Index3 n(i, j, k);
        const double exact = sphere.distance(g.node_to_world(n));
        const double v = phi.value(n);
        if (std::abs(exact) < 3 * h - 1e-9) {
          max_err = std::max(max_err, std::abs(v - exact));
          ++band_nodes;
        } else {
          // outside the band: the clamped value with the right sign
          EXPECT_EQ(v > 0, exact > 0) << i << " " << j << " " << k;
          EXPECT_NEAR(std::abs(v), 3 * h, 1e-6);
        }
      }
  EXPECT_LT(max_err, 1e-6);
  EXPECT_EQ(phi.active_voxel_count(), band_nodes);
  // the band is a thin shell: far fewer nodes than the volume
  EXPECT_LT(phi.block_count() * kBlockVoxels, g.node_count() / 2);
  EXPECT_EQ(count_components(phi, true), 1);
  EXPECT_EQ(count_components(phi, false), 1);
}

TEST(LevelSet, SamplerValueGradientCurvatureOnASphere) {
  const double h = 1.0 / 32, R = 0.7;
  const SphereShape sphere(Vec3(0.0), R, h);
  const auto phi = LevelSetD::from_source(unit_grid(h, 1.0), 3.0, sphere);
  Motion motion;
  motion.normal_speed = 0.5;
  motion.curvature_coefficient = 0.1;
  const auto s = phi.sampler(&motion);
  for (const Vec3 dir : {Vec3(1, 0, 0), glm::normalize(Vec3(1, 2, -0.5)), glm::normalize(Vec3(-0.3, -0.4, 0.9))}) {
    const Vec3 p = dir * R;
    EXPECT_NEAR(s.value(p), 0.0, 2e-3);
    EXPECT_NEAR(s.value(dir * (R + 0.05)), 0.05, 2e-3);
    const Vec3 grad = s.gradient(p);
    EXPECT_NEAR(glm::length(grad), 1.0, 1e-2);
    EXPECT_GT(glm::dot(glm::normalize(grad), dir), 0.999);
    EXPECT_NEAR(s.curvature(p), 2.0 / R, 0.05 * 2.0 / R);
    // V = (a - b kappa) n
    const Vec3 v = s.velocity(p);
    EXPECT_NEAR(glm::dot(v, dir), 0.5 - 0.1 * 2.0 / R, 0.01);
  }
  // far away: clamped to the band
  EXPECT_NEAR(s.value(Vec3(0.0)), -3 * h, 1e-9);
  EXPECT_NEAR(s.value(Vec3(0.99, 0.99, 0.99)), 3 * h, 1e-9);
}

TYPED_TEST(LevelSetTyped, PrecomputedNodeFieldsGiveTheSameQueriesAsTheStencils) {
  // A star (curvatures of both signs) with queries everywhere in and beyond the band: the
  // sampler on compute_node_fields() must return exactly what the per-query stencils return,
  // also next to unallocated blocks and beyond the domain.
  const double h = 1.0 / 16;
  const StarShape star(Vec3(0.02, -0.01, 0.0), 0.35, 0.12, 0.7, h);
  const auto phi = LevelSetT<TypeParam>::from_source(unit_grid(h, 1.0), 3.0, star);
  NodeFieldsT<TypeParam> fields;
  compute_node_fields(phi.grid(), phi.grid().values().data(), fields);
  ASSERT_EQ(fields.nodes.size(), phi.grid().values().size());
  Motion motion;
  motion.normal_speed = 0.2;
  motion.curvature_coefficient = 1.0;
  const auto direct = phi.sampler(&motion);
  const LevelSetSampler<TypeParam> cached(phi.grid(), phi.grid().values().data(), &motion, 0.0, &fields);
  int band_points = 0;
  for (int i = 0; i < 4000; ++i) {
    // deterministic quasi-random points covering [-1.1, 1.1]^3 (a little beyond the grid)
    const Vec3 p(std::fmod(i * 0.618034, 1.0), std::fmod(i * 0.754878, 1.0), std::fmod(i * 0.569840, 1.0));
    const Vec3 x = 2.2 * p - Vec3(1.1);
    EXPECT_EQ(cached.value(x), direct.value(x));
    EXPECT_EQ(cached.gradient(x), direct.gradient(x)) << x.x << " " << x.y << " " << x.z;
    EXPECT_EQ(cached.curvature(x), direct.curvature(x)) << x.x << " " << x.y << " " << x.z;
    EXPECT_EQ(cached.velocity(x), direct.velocity(x));
    if (std::abs(direct.value(x)) < 2 * h) ++band_points;
  }
  EXPECT_GT(band_points, 100); // the comparison covered the band, not only the far field
  for (int k = 0; k < 20; ++k) {
    const Index3 n(k, 2 * k, 31 - k);
    EXPECT_EQ(cached.node_curvature(n), direct.node_curvature(n));
    EXPECT_EQ(cached.node_gradient(n), direct.node_gradient(n));
  }
}

TEST(LevelSet, FloodFillSignsATorusHoleOutside) {
  const double h = 1.0 / 16;
  const TorusShape torus(Vec3(0.0), 0.8, 0.3, h);
  const auto phi = LevelSet::from_source(unit_grid(h), 3.0, torus);
  EXPECT_GT(phi.value(unit_grid(h).dims / 2), 0.0f); // centre of the hole: outside
  EXPECT_EQ(count_components(phi, true), 1);
  EXPECT_EQ(count_components(phi, false), 1);
  EXPECT_NEAR(enclosed_volume(phi), torus.volume(), 0.03 * torus.volume());
}

TEST(LevelSet, SaveLoadRoundTripAcrossValueTypes) {
  const double h = 1.0 / 16;
  const SphereShape sphere(Vec3(0.05), 0.6, h);
  const auto phi = LevelSet::from_source(unit_grid(h), 3.0, sphere);
  std::stringstream buffer;
  phi.save(buffer);
  const auto back = LevelSet::load(buffer);
  EXPECT_EQ(back.geometry().dims, phi.geometry().dims);
  EXPECT_EQ(back.geometry().spacing, phi.geometry().spacing);
  EXPECT_EQ(back.half_width(), phi.half_width());
  EXPECT_EQ(back.block_count(), phi.block_count());
  EXPECT_EQ(back.grid().values(), phi.grid().values());
  EXPECT_EQ(back.grid().table(), phi.grid().table());
  std::stringstream again(buffer.str());
  const auto as_double = LevelSetD::load(again);
  for (int i = 0; i < 40; ++i) {
    const Index3 n(i, 20, 17);
    EXPECT_EQ(as_double.value(n), double(phi.value(n)));
  }
}

TEST(LevelSet, LoadRejectsMalformedStreams) {
  const double h = 1.0 / 8;
  const SphereShape sphere(Vec3(0.0), 0.6, h);
  const auto phi = LevelSet::from_source(unit_grid(h), 3.0, sphere);
  std::stringstream buffer;
  phi.save(buffer);
  const std::string good = buffer.str();
  auto load = [](const std::string& bytes) {
    std::stringstream in(bytes);
    return LevelSet::load(in);
  };
  EXPECT_THROW(load(""), LevelSetFormatError);
  EXPECT_THROW(load("NOTALEVELSET"), LevelSetFormatError);
  for (std::size_t cut : {std::size_t(10), std::size_t(40), good.size() / 2, good.size() - 1})
    EXPECT_THROW(load(good.substr(0, cut)), LevelSetFormatError) << cut;
  std::string bad_version = good;
  bad_version[8] = 7;
  EXPECT_THROW(load(bad_version), LevelSetFormatError);
  std::string bad_spacing = good;
  for (int i = 0; i < 8; ++i) bad_spacing[16 + 24 + i] = char(0xff); // spacing = NaN
  EXPECT_THROW(load(bad_spacing), LevelSetFormatError);
  EXPECT_NO_THROW(load(good));
}

TEST(LevelSet, SliceCsvHasOneRowPerNode) {
  const double h = 1.0 / 8;
  const SphereShape sphere(Vec3(0.0), 0.6, h);
  const auto phi = LevelSet::from_source(unit_grid(h), 3.0, sphere);
  std::ostringstream out;
  phi.write_slice_csv(out, 2, phi.geometry().dims.z / 2);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "i,j,x,y,phi");
  int rows = 0, negative = 0;
  while (std::getline(in, line)) {
    ++rows;
    if (line.find(",-") != std::string::npos && line.rfind(",-") > line.rfind(',') - 1) ++negative;
  }
  EXPECT_EQ(rows, phi.geometry().dims.x * phi.geometry().dims.y);
  EXPECT_GT(negative, 0);
  EXPECT_THROW(phi.write_slice_csv(out, 3, 0), levelset::Error);
  EXPECT_THROW(phi.write_slice_csv(out, 0, 1000), levelset::Error);
}

TEST(LevelSet, RejectsBadArguments) {
  GridGeometry g = unit_grid(0.1);
  EXPECT_THROW(LevelSet(g, 1.0), levelset::Error);
  g.spacing = 0.0;
  EXPECT_THROW(LevelSet(g, 3.0), levelset::Error);
  g.spacing = 0.1;
  g.dims = Index3(0, 4, 4);
  EXPECT_THROW(LevelSet(g, 3.0), levelset::Error);
}
