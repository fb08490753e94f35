// Texture-space Jacobians from neighbours: exact for affine maps, seam-aware, per texture.
#include "levelset/base/error.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/texturemap/texture_jacobian.h"
#include "support/test_models.h"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

using namespace levelset;
using namespace levelset::texturemap;

namespace {

/// A square lattice of spacing h in the plane z = 0 (normals +z), jittered rows so no
/// neighbourhood is degenerate.
struct Plane {
  std::vector<Vec3> positions, normals;
};
Plane lattice(int side, double h) {
  Plane p;
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      p.positions.emplace_back((i + 0.5 * (j % 2)) * h, j * h, 0.0);
      p.normals.emplace_back(0.0, 0.0, 1.0);
    }
  return p;
}

void expect_near(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

} // namespace

TEST(PeriodicDifference, TakesTheNearestCopy) {
  EXPECT_NEAR(periodic_difference({0.95, 0.2}, {0.05, 0.3}).x, 0.1, 1e-12);
  EXPECT_NEAR(periodic_difference({0.05, 0.2}, {0.95, 0.3}).x, -0.1, 1e-12);
  EXPECT_NEAR(periodic_difference({0.05, 0.2}, {0.95, 0.3}).y, 0.1, 1e-12);
  EXPECT_NEAR(periodic_difference({0.2, 0.9}, {0.6, 0.1}).y, 0.2, 1e-12);
}

TEST(UvGradients, AffineMapOfAPlaneIsExact) {
  const Plane p = lattice(20, 0.01);
  std::vector<Vec2> uvs;
  for (const Vec3& x : p.positions)
    uvs.emplace_back(0.1 + 3.0 * x.x + 1.0 * x.y, 0.2 - 0.5 * x.x + 2.0 * x.y);
  const auto g = estimate_uv_gradients(p.positions, p.normals, uvs);
  ASSERT_EQ(g.size(), p.positions.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    expect_near(g[i].u, Vec3(3.0, 1.0, 0.0), 1e-9);
    expect_near(g[i].v, Vec3(-0.5, 2.0, 0.0), 1e-9);
  }
  // apply() extrapolates the map across the splat.
  EXPECT_NEAR(g[0].apply(Vec3(0.02, 0.01, 0.0)).x, 0.07, 1e-9);
}

TEST(UvGradients, NoJumpAcrossTheSeam) {
  // u = frac(5 x + 0.9) wraps from 1 to 0 inside the lattice (at x = 0.02 and 0.22).
  const Plane p = lattice(30, 0.01);
  std::vector<Vec2> uvs;
  for (const Vec3& x : p.positions) {
    const double u = 5.0 * x.x + 0.9;
    uvs.emplace_back(u - std::floor(u), 0.5 + x.y);
  }
  const auto g = estimate_uv_gradients(p.positions, p.normals, uvs);
  std::size_t next_to_seam = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    expect_near(g[i].u, Vec3(5.0, 0.0, 0.0), 1e-9);
    if (uvs[i].x > 0.97 || uvs[i].x < 0.03) ++next_to_seam;
  }
  EXPECT_GT(next_to_seam, 50u); // the seam runs through the lattice
}

TEST(UvGradients, OnlyNeighboursOfTheSameTexture) {
  // Left half texture 0 with u = 2x, right half texture 3 with u = -7x: the surfels along the
  // border get their own half's gradient.
  const Plane p = lattice(20, 0.01);
  std::vector<Vec2> uvs;
  std::vector<std::uint8_t> ids;
  for (const Vec3& x : p.positions) {
    const bool right = x.x > 0.1;
    ids.push_back(right ? 3 : 0);
    uvs.emplace_back(right ? 0.9 - 7.0 * x.x : 2.0 * x.x, x.y);
  }
  const auto g = estimate_uv_gradients(p.positions, p.normals, uvs, ids);
  for (std::size_t i = 0; i < g.size(); ++i)
    expect_near(g[i].u, Vec3(ids[i] == 3 ? -7.0 : 2.0, 0.0, 0.0), 1e-9);
  // Mixing the halves would not fit: the same data without IDs bends the border's gradients.
  const auto mixed = estimate_uv_gradients(p.positions, p.normals, uvs);
  double worst = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i)
    worst = std::max(worst, glm::length(mixed[i].u - g[i].u));
  EXPECT_GT(worst, 1.0);
}

TEST(UvGradients, SphereDefaultCoordinates) {
  // Unit sphere, (u, v) = (theta / pi, phi / 2pi): on the equator |grad u| = 1 / pi along the
  // meridian (south) and |grad v| = 1 / 2pi along the parallel (east), across phi = 0 too, within 5
  // % (the fit is linear, the sphere curved).
  const auto s = mapping_test::fibonacci_sphere(20000);
  const spheremap::SphereFrame frame;
  std::vector<Vec2> uvs;
  for (const Vec3& d : s.positions)
    uvs.push_back(spheremap::default_uv(frame.angles(d), spheremap::UvLayout::ThetaPhi));
  const auto g = estimate_uv_gradients(s.positions, s.normals, uvs);
  int checked = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Vec3& d = s.positions[i];
    if (std::abs(d.z) > 0.05) continue;
    const Vec3 east = glm::normalize(Vec3(-d.y, d.x, 0.0)), south(0.0, 0.0, -1.0);
    expect_near(g[i].u, south / std::numbers::pi, 0.05 / std::numbers::pi);
    expect_near(g[i].v, east / (2.0 * std::numbers::pi), 0.05 / (2.0 * std::numbers::pi));
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(UvGradients, DegenerateNeighbourhoodGivesZero) {
  std::vector<Vec3> pos, nrm;
  std::vector<Vec2> uvs;
  for (int i = 0; i < 10; ++i) {
    pos.emplace_back(0.1 * i, 0.0, 0.0);
    nrm.emplace_back(0.0, 0.0, 1.0);
    uvs.emplace_back(0.1 * i, 0.0);
  }
  for (const UvGradient& g : estimate_uv_gradients(pos, nrm, uvs)) {
    EXPECT_EQ(g.u, Vec3(0.0));
    EXPECT_EQ(g.v, Vec3(0.0));
  }
}

TEST(UvGradients, RejectsMismatchedInput) {
  const Plane p = lattice(4, 0.1);
  std::vector<Vec2> uvs(p.positions.size() - 1);
  EXPECT_THROW((void)estimate_uv_gradients(p.positions, p.normals, uvs), Error);
  uvs.resize(p.positions.size());
  EXPECT_THROW((void)estimate_uv_gradients(p.positions, p.normals, uvs, {}, 1), Error);
  const std::vector<std::uint8_t> ids(3, 0);
  EXPECT_THROW((void)estimate_uv_gradients(p.positions, p.normals, uvs, ids), Error);
}
