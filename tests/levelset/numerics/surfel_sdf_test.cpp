// SurfelSdf on a sampled sphere (exact SDF known) and on the shared models.
#include "levelset/numerics/surfel_sdf.h"
#include "levelset/base/error.h"

#include "support/xyzn_test_io.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

namespace levelset::numerics {
namespace {

using Sample = testing::XyznModel;
using testing::fibonacci_sphere;

/// phi sampled on the nodes of a small dense grid with trilinear interpolation (test-local).
struct DenseField {
  GridGeometry g;
  std::vector<double> phi;
  DenseField(const SdfSource& sdf, const GridGeometry& geometry) : g(geometry) {
    phi.resize(std::size_t(g.node_count()));
    for (int k = 0; k < g.dims.z; ++k)
      for (int j = 0; j < g.dims.y; ++j)
        for (int i = 0; i < g.dims.x; ++i) phi[index(i, j, k)] = sdf.signed_distance(g.node_to_world({i, j, k}));
  }
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return std::size_t(i) + std::size_t(g.dims.x) * (std::size_t(j) + std::size_t(g.dims.y) * std::size_t(k));
  }
  [[nodiscard]] double value(const Vec3& p) const {
    const Vec3 x = g.world_to_index(p);
    const Index3 b = glm::clamp(Index3(glm::floor(x)), Index3(0), g.dims - Index3(2));
    const Vec3 f = x - Vec3(b);
    double v = 0.0;
    for (int c = 0; c < 8; ++c) {
      const Index3 o(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      const double w = (o.x ? f.x : 1 - f.x) * (o.y ? f.y : 1 - f.y) * (o.z ? f.z : 1 - f.z);
      v += w * phi[index(b.x + o.x, b.y + o.y, b.z + o.z)];
    }
    return v;
  }
};

GridGeometry grid_for(const Vec3& lo, const Vec3& hi, double h) {
  GridGeometry g;
  g.origin = lo;
  g.spacing = h;
  g.dims = Index3(glm::ceil((hi - lo) / h)) + Index3(1);
  return g;
}

TEST(SurfelSdf, ZeroAtEverySurfelAndExactAlongNormals) {
  const Sample s = fibonacci_sphere(4000, 1.0, Vec3(0.1, -0.2, 0.3));
  const SurfelSdf sdf(s.positions, s.normals, s.radii);
  EXPECT_EQ(sdf.seed_points().size(), s.positions.size());
  for (std::size_t i = 0; i < s.positions.size(); i += 7) {
    EXPECT_EQ(sdf.signed_distance(s.positions[i]), 0.0);
    const double d = 0.05;
    EXPECT_NEAR(sdf.signed_distance(s.positions[i] - d * s.normals[i]), -d, 1e-9);
    EXPECT_NEAR(sdf.signed_distance(s.positions[i] + d * s.normals[i]), d, 5e-3);
  }
}

TEST(SurfelSdf, SphereSdfOnGridWithinToleranceAndSignRightEverywhere) {
  const double R = 1.0;
  const Vec3 c(0.1, -0.2, 0.3);
  const Sample s = fibonacci_sphere(4000, R, c);
  const SurfelSdf sdf(s.positions, s.normals, s.radii);
  // h = 0.7 x radius, the method's spacing
  const double h = 0.7 * s.radii[0];
  const DenseField field(sdf, grid_for(c - Vec3(1.3), c + Vec3(1.3), h));
  const GridGeometry& g = field.g;
  double max_error = 0.0;
  double worst_wrong_sign = 0.0; // largest |exact| among nodes with the wrong sign
  int wrong_sign = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        const Vec3 p = g.node_to_world({i, j, k});
        const double exact = glm::length(p - c) - R;
        const double phi = field.phi[field.index(i, j, k)];
        if (std::abs(exact) < 4.0 * h) max_error = std::max(max_error, std::abs(phi - exact));
        if ((phi < 0.0) != (exact < 0.0)) {
          ++wrong_sign;
          worst_wrong_sign = std::max(worst_wrong_sign, std::abs(exact));
        }
      }
  // A sampled surface is only known to O(spacing^2 / R): nodes closer than that to the
  // true sphere may fall on either side of the surfel surface, nothing else may.
  EXPECT_LT(worst_wrong_sign, 0.01 * h) << wrong_sign << " nodes with the wrong sign";
  EXPECT_LT(max_error, 0.1 * h) << "h = " << h;
  // The discrete zero set passes within 0.1 h of every input surfel.
  double worst = 0.0;
  for (const Vec3& p : s.positions) worst = std::max(worst, std::abs(field.value(p)));
  EXPECT_LT(worst, 0.1 * h);
}

TEST(SurfelSdf, SignSurvivesNoisyAndFlippedNormals) {
  const Vec3 c(0.0);
  Sample s = fibonacci_sphere(3000, 1.0, c);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.25);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (Vec3& n : s.normals) {
    n = glm::normalize(n + Vec3(noise(rng), noise(rng), noise(rng)));
    if (u(rng) < 0.05) n = -n; // 5 % of the normals point inward
  }
  const SurfelSdf sdf(s.positions, s.normals, s.radii);
  const double h = 0.7 * s.radii[0];
  const GridGeometry g = grid_for(Vec3(-1.3), Vec3(1.3), h);
  int wrong = 0, checked = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        const Vec3 p = g.node_to_world({i, j, k});
        const double exact = glm::length(p) - 1.0;
        if (std::abs(exact) < 0.5 * h) continue; // the zero set itself moves with the noise
        ++checked;
        if ((sdf.signed_distance(p) < 0.0) != (exact < 0.0)) ++wrong;
      }
  EXPECT_GT(checked, 10000);
  EXPECT_EQ(wrong, 0);
}

// On the shared models: p + eps n is outside, p - eps n inside, for every surfel
// (eps = a quarter of the median surfel radius), and far points are outside.
class SurfelSdfModel : public ::testing::TestWithParam<const char*> {};

TEST_P(SurfelSdfModel, InsideOutsideAlongNormals) {
  const auto model = testing::load_xyzn(testing::test_model(GetParam()));
  ASSERT_FALSE(model.positions.empty());
  const SurfelSdf sdf(model.positions, model.normals, model.radii);
  std::vector<double> r = model.radii;
  std::nth_element(r.begin(), r.begin() + std::ptrdiff_t(r.size() / 2), r.end());
  const double eps = 0.25 * r[r.size() / 2];
  int wrong = 0;
  for (std::size_t i = 0; i < model.positions.size(); ++i) {
    const Vec3 n = glm::normalize(model.normals[i]);
    if (sdf.signed_distance(model.positions[i] + eps * n) <= 0.0) ++wrong;
    if (sdf.signed_distance(model.positions[i] - eps * n) >= 0.0) ++wrong;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(sdf.signed_distance(Vec3(1e3)), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Shared, SurfelSdfModel, ::testing::Values("sphere", "star", "bunny_coarse"));

TEST(SurfelSdf, RejectsBadInput) {
  const Sample s = fibonacci_sphere(10, 1.0, Vec3(0.0));
  EXPECT_THROW(SurfelSdf({}, {}, {}), levelset::Error);
  std::vector<Vec3> normals = s.normals;
  normals[2] = Vec3(0.0);
  EXPECT_THROW(SurfelSdf(s.positions, normals, s.radii), levelset::Error);
  std::vector<double> radii = s.radii;
  radii[1] = 0.0;
  EXPECT_THROW(SurfelSdf(s.positions, s.normals, radii), levelset::Error);
  EXPECT_THROW(SurfelSdf(s.positions, std::span<const Vec3>(s.normals).first(3), s.radii), levelset::Error);
  SurfelSdfOptions options;
  options.neighbors = 0;
  EXPECT_THROW(SurfelSdf(s.positions, s.normals, s.radii, options), levelset::Error);
}

} // namespace
} // namespace levelset::numerics
