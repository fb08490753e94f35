// Distortion of a texture mapping: none for a similarity, known values for a stretch, mirror
// images inverted, whole periods unwrapped, image proportions.
#include "levelset/texturemap/texture_distortion.h"

#include "levelset/base/error.h"

#include <gtest/gtest.h>

#include <functional>

using namespace levelset;
using namespace levelset::texturemap;

namespace {

/// A 10 x 10 grid of the plane z = 0, each square split into two counter-clockwise triangles.
struct Grid {
  std::vector<Vec3> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

Grid grid() {
  Grid g;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) g.positions.emplace_back(0.1 * i, 0.1 * j, 0.0);
  auto id = [](int i, int j) { return std::uint32_t(j * 10 + i); };
  for (int j = 0; j + 1 < 10; ++j)
    for (int i = 0; i + 1 < 10; ++i) {
      g.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      g.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return g;
}

std::vector<Vec2> map(const Grid& g, const std::function<Vec2(const Vec3&)>& f) {
  std::vector<Vec2> uv;
  for (const Vec3& p : g.positions) uv.push_back(f(p));
  return uv;
}

} // namespace

TEST(TextureDistortion, ASimilarityDistortsNothing) {
  const Grid g = grid();
  const std::vector<std::uint8_t> all(g.positions.size(), 1);
  const auto uv = map(g, [](const Vec3& p) { return Vec2(0.2 + 0.6 * p.x - 0.8 * p.y, 0.1 + 0.8 * p.x + 0.6 * p.y); });
  const TextureDistortion d = measure_texture_distortion(g.triangles, g.positions, uv, all, 1.0, 1);
  EXPECT_EQ(d.triangles, 162u);
  EXPECT_EQ(d.inverted, 0u);
  EXPECT_NEAR(d.angle_mean, 0.0, 1e-6);
  EXPECT_NEAR(d.area_mean, 1.0, 1e-9);
  EXPECT_NEAR(d.area_p95, 1.0, 1e-9);
}

TEST(TextureDistortion, AStretchDistortsAnglesNotRelativeAreas) {
  const Grid g = grid();
  const std::vector<std::uint8_t> all(g.positions.size(), 1);
  const auto uv = map(g, [](const Vec3& p) { return Vec2(2.0 * p.x, p.y); });
  const TextureDistortion d = measure_texture_distortion(g.triangles, g.positions, uv, all);
  // Each right isosceles triangle's corners: 90, 45, 45 degrees become 90, 26.57, 63.43 (or
  // 90, 63.43, 26.57): two corners off by 18.43 degrees, one right.
  EXPECT_NEAR(d.angle_mean, 2.0 * 18.4349 / 3.0, 1e-3);
  EXPECT_NEAR(d.area_mean, 1.0, 1e-9); // one scale everywhere
  // The image in its own proportions: u scaled by width / height = 1/2 undoes the stretch.
  EXPECT_NEAR(measure_texture_distortion(g.triangles, g.positions, uv, all, 0.5).angle_mean, 0.0, 1e-6);
}

TEST(TextureDistortion, MirrorImagesAreInvertedAndTheMajoritySetsTheOrientation) {
  const Grid g = grid();
  const std::vector<std::uint8_t> all(g.positions.size(), 1);
  const auto mirrored = map(g, [](const Vec3& p) { return Vec2(-p.x, p.y); });
  EXPECT_EQ(measure_texture_distortion(g.triangles, g.positions, mirrored, all, 1.0, 1).inverted, 162u);
  EXPECT_EQ(measure_texture_distortion(g.triangles, g.positions, mirrored, all, 1.0, -1).inverted, 0u);
  EXPECT_EQ(measure_texture_distortion(g.triangles, g.positions, mirrored, all).inverted, 0u);
}

TEST(TextureDistortion, WholePeriodsAreUnwrappedAndNonMembersSkipped) {
  const Grid g = grid();
  std::vector<std::uint8_t> all(g.positions.size(), 1);
  const auto uv = map(g, [](const Vec3& p) { return Vec2(0.5 * p.x + 0.7, 0.5 * p.y); });
  auto wrapped = uv;
  for (Vec2& q : wrapped)
    if (q.x >= 1.0) q.x -= 1.0; // the seam runs through the grid
  const TextureDistortion a = measure_texture_distortion(g.triangles, g.positions, uv, all);
  const TextureDistortion b = measure_texture_distortion(g.triangles, g.positions, wrapped, all);
  EXPECT_EQ(b.inverted, 0u);
  EXPECT_NEAR(b.angle_mean, a.angle_mean, 1e-9);
  EXPECT_NEAR(b.area_p95, a.area_p95, 1e-9);
  all[0] = 0; // a corner of two triangles
  EXPECT_EQ(measure_texture_distortion(g.triangles, g.positions, uv, all).triangles, 160u);
  EXPECT_THROW((void)measure_texture_distortion(g.triangles, g.positions, std::vector<Vec2>(3), all), levelset::Error);
}

TEST(TextureDistortion, ByIdMeasuresEveryTexturePresent) {
  const Grid g = grid();
  std::vector<std::uint8_t> ids(g.positions.size(), 0);
  for (std::size_t i = 50; i < ids.size(); ++i) ids[i] = 3; // the upper half
  const auto uv = map(g, [](const Vec3& p) { return Vec2(p.x, p.y); });
  const auto by_id = texture_distortion_by_id(g.triangles, g.positions, ids, uv);
  ASSERT_EQ(by_id.size(), 2u);
  EXPECT_EQ(by_id.at(0).triangles, 72u); // rows 0-4: 4 rows of squares
  EXPECT_EQ(by_id.at(3).triangles, 72u);
}
