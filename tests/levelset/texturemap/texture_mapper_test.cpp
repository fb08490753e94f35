// Anchor triangulation on the sphere and per-surfel texture coordinates.
#include "levelset/texturemap/texture_mapper.h"
#include "levelset/base/error.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <numbers>

using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::spheremap;
using namespace levelset::texturemap;

namespace {

Vec3 dir(double theta_deg, double phi_deg) {
  return SphereFrame{}.direction({theta_deg * std::numbers::pi / 180, phi_deg * std::numbers::pi / 180});
}

Parameterization radial(const std::vector<Vec3>& positions, Vec3 center = Vec3(0.0)) {
  std::vector<Vec3> normals(positions.size(), Vec3(0, 0, 1));
  ParameterizationOptions o;
  o.center = center;
  return parameterize({positions, normals}, o);
}

} // namespace

TEST(AnchorTriangulation, ThreeAnchorsGiveOneSphericalTriangle) {
  const AnchorTriangulation t({dir(80, 10), dir(80, 40), dir(50, 25)}, {{0, 0}, {1, 0}, {0, 1}});
  ASSERT_EQ(t.triangles().size(), 1u);
  EXPECT_TRUE(t.locate(dir(70, 25)).has_value());
  EXPECT_FALSE(t.locate(dir(100, 25)).has_value());
  EXPECT_FALSE(t.locate(-dir(70, 25)).has_value()); // the antipode: the "outer" face does not count
  const auto corner = t.locate(dir(80, 10));
  ASSERT_TRUE(corner.has_value());
  EXPECT_LT(glm::length(t.interpolate(*corner) - Vec2(0, 0)), 1e-9);
}

TEST(AnchorTriangulation, HemisphereAnchorsLeaveTheOtherSideUncovered) {
  std::vector<Vec3> d;
  std::vector<Vec2> uv;
  for (int k = 0; k < 6; ++k) {
    d.push_back(dir(60, 60.0 * k));
    uv.emplace_back(k / 6.0, 0.5);
  }
  d.push_back(dir(5, 0));
  uv.emplace_back(0.5, 0.5);
  const AnchorTriangulation t(d, uv);
  EXPECT_EQ(t.triangles().size(), 6u); // the fan round the pole; no facet closing the bottom
  EXPECT_TRUE(t.locate(dir(30, 100)).has_value());
  EXPECT_FALSE(t.locate(dir(90, 0)).has_value());
  EXPECT_FALSE(t.locate(dir(179, 0)).has_value());
}

TEST(AnchorTriangulation, AnchorsAroundTheSphereCoverEverything) {
  const std::vector<Vec3> d = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const AnchorTriangulation t(d, std::vector<Vec2>(6, Vec2(0.5)));
  EXPECT_EQ(t.triangles().size(), 8u);
  const SurfelCloud m = mapping_test::fibonacci_sphere(3000);
  for (const Vec3& p : m.positions) EXPECT_TRUE(t.locate(p).has_value());
}

TEST(AnchorTriangulation, RejectsDegenerateSets) {
  EXPECT_THROW(AnchorTriangulation({dir(10, 0), dir(20, 0)}, {{0, 0}, {1, 1}}), levelset::Error);
  EXPECT_THROW(AnchorTriangulation({dir(10, 0), dir(10, 0), dir(20, 30)}, {{0, 0}, {1, 1}, {0, 1}}), levelset::Error);
  // All on one great circle (the equator): no spherical triangle.
  EXPECT_THROW(AnchorTriangulation({dir(90, 0), dir(90, 90), dir(90, 200), dir(90, 300)},
                                   {{0, 0}, {1, 1}, {0, 1}, {1, 0}}),
               levelset::Error);
}

// Done-when: "Three anchors on a flat-ish patch reproduce the affine map of their triangle."
TEST(MapCoordinates, ThreeAnchorsOnAFlatPatchReproduceTheAffineMap) {
  std::vector<Vec3> pos; // a 41 x 41 grid on the plane z = 2, seen from the origin
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) pos.emplace_back(0.05 * i, 0.05 * j, 2.0);
  const Parameterization p = radial(pos);
  auto affine = [](const Vec3& x) { return Vec2(0.3 + 0.7 * x.x - 0.2 * x.y, 0.1 + 0.25 * x.x + 0.9 * x.y); };
  const std::size_t a = 0, b = 40, c = 41 * 41 - 21; // two grid corners and the middle of the far edge
  std::vector<ResolvedAnchor> anchors;
  for (std::size_t s : {a, b, c}) anchors.push_back({s, 2, affine(pos[s])});
  const SurfelMapping m = map_coordinates(p, anchors, &pos);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (!m.anchored[i]) {
      EXPECT_EQ(m.texture[i], 0);
      EXPECT_EQ(m.uv[i], p.default_uv(i));
      continue;
    }
    ++inside;
    EXPECT_EQ(m.texture[i], 2);
    EXPECT_NEAR(m.uv[i].x, affine(pos[i]).x, 1e-9) << i;
    EXPECT_NEAR(m.uv[i].y, affine(pos[i]).y, 1e-9) << i;
  }
  EXPECT_GT(inside, 400u); // half the square, roughly
  EXPECT_EQ(m.per_texture[2], inside);
}

// Done-when: "an 'eye' patch with texture 1 over a texture-0 default works".
TEST(MapCoordinates, EyePatchOnTextureOneOverTheDefault) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(4000);
  const Parameterization p = radial(s.positions);
  // Eye anchors: the surfels nearest to four directions around theta = 90, phi = 0.
  auto nearest = [&](const Vec3& d) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (glm::dot(s.positions[i], d) > glm::dot(s.positions[best], d)) best = i;
    return best;
  };
  std::vector<ResolvedAnchor> anchors = {{nearest(dir(70, -20)), 1, {0, 0}},
                                         {nearest(dir(70, 20)), 1, {1, 0}},
                                         {nearest(dir(110, 20)), 1, {1, 1}},
                                         {nearest(dir(110, -20)), 1, {0, 1}}};
  const SurfelMapping m = map_coordinates(p, anchors);
  const std::size_t centre = nearest(dir(90, 0)), far = nearest(dir(90, 180));
  EXPECT_EQ(m.texture[centre], 1);
  EXPECT_NEAR(m.uv[centre].x, 0.5, 0.05);
  EXPECT_NEAR(m.uv[centre].y, 0.5, 0.05);
  EXPECT_EQ(m.texture[far], 0);
  EXPECT_EQ(m.uv[far], p.default_uv(far));
  EXPECT_GT(m.per_texture[1], 50u);
  EXPECT_EQ(m.per_texture[0] + m.per_texture[1], s.size());

  // A texture-2 patch overlapping the eye wins where they overlap (higher ID).
  anchors.push_back({nearest(dir(80, -5)), 2, {0, 0}});
  anchors.push_back({nearest(dir(80, 30)), 2, {1, 0}});
  anchors.push_back({nearest(dir(100, 10)), 2, {0, 1}});
  const SurfelMapping both = map_coordinates(p, anchors);
  EXPECT_EQ(both.texture[nearest(dir(88, 10))], 2);
  EXPECT_EQ(both.texture[nearest(dir(105, -15))], 1);
}

// Done-when: "anchors spanning the phi seam work".
TEST(MapCoordinates, AnchorsAcrossThePhiSeamInterpolateContinuously) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(6000);
  std::vector<Vec3> extra = {dir(60, 340), dir(60, 20), dir(120, 20), dir(120, 340)};
  std::vector<Vec3> pos = s.positions;
  const std::size_t first = pos.size();
  pos.insert(pos.end(), extra.begin(), extra.end());
  const Parameterization q = radial(pos);
  // u follows phi across the seam: phi 340 -> u 0, phi 20 -> u 1.
  std::vector<ResolvedAnchor> anchors = {
      {first, 3, {0, 0}}, {first + 1, 3, {1, 0}}, {first + 2, 3, {1, 1}}, {first + 3, 3, {0, 1}}};
  const SurfelMapping m = map_coordinates(q, anchors);
  std::size_t covered = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec2 a = q.angles(i) * (180 / std::numbers::pi);
    const double phi = a.y > 180 ? a.y - 360 : a.y; // -180..180
    const bool inside_box = a.x > 65 && a.x < 115 && std::abs(phi) < 15;
    if (!inside_box) continue;
    ++covered;
    ASSERT_EQ(m.texture[i], 3) << "theta " << a.x << " phi " << phi;
    // The projective interpolation is not linear in phi, but monotone and seam-free.
    EXPECT_NEAR(m.uv[i].x, 0.5 + phi / 40.0, 0.08) << phi;
  }
  EXPECT_GT(covered, 50u);
}

TEST(MapCoordinates, NoAnchorsMeansTextureZeroWithDefaultCoordinates) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(300);
  const Parameterization p = radial(s.positions);
  const SurfelMapping m = map_coordinates(p, {});
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(m.texture[i], 0);
    EXPECT_EQ(m.uv[i], p.default_uv(i));
  }
  EXPECT_EQ(m.per_texture[0], s.size());
}

TEST(MapCoordinates, ClearErrors) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(300);
  const Parameterization p = radial(s.positions);
  try {
    (void)map_coordinates(p, {{1, 4, {0, 0}}, {2, 4, {1, 1}}});
    FAIL() << "expected an error";
  } catch (const levelset::Error& e) {
    EXPECT_NE(std::string(e.what()).find("texture 4 has 2 anchor"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)map_coordinates(p, {{1, 0, {}}, {2, 0, {}}, {300, 0, {}}}), levelset::Error);
}

TEST(TextureFootprints, ScaleWithRadiusAndUvRate) {
  std::vector<Vec3> pos;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) pos.emplace_back(0.1 * i, 0.1 * j, 0.0);
  SurfelMapping m;
  m.texture.assign(pos.size(), 0);
  m.anchored.assign(pos.size(), 1);
  for (const Vec3& x : pos) m.uv.emplace_back(0.02 * x.x, 0.04 * x.y); // du/dx = 0.02, dv/dy = 0.04
  const std::vector<double> radii(pos.size(), 0.5);
  const auto f = texture_footprints(pos, radii, m);
  const std::size_t mid = 10 * 20 + 10;
  EXPECT_GT(f[mid].x, 0.0);
  EXPECT_LE(f[mid].x, 0.5 * 0.02 + 1e-12);
  EXPECT_LE(f[mid].y, 0.5 * 0.04 + 1e-12);
  EXPECT_GT(f[mid].y, f[mid].x);
}
