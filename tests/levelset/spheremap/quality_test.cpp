// Quality measures: identity maps are perfect, mirrored maps fold everywhere.
#include "levelset/spheremap/quality.h"
#include "levelset/base/error.h"
#include "levelset/surfels/xyzn.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>


using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::surfelgraph;
using namespace levelset::spheremap;

namespace {
std::vector<Vec3> unit(const std::vector<Vec3>& p) {
  std::vector<Vec3> d;
  for (const Vec3& x : p) d.push_back(glm::normalize(x));
  return d;
}
} // namespace

TEST(Quality, SphereOnItselfIsPerfect) {
  const SurfelCloud m = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  const TriangleMesh mesh = read_off(mapping_test::test_model("sphere.off"));
  ASSERT_EQ(mesh.vertices.size(), m.size());
  ASSERT_EQ(mesh.triangles.size(), 1848u);
  const auto dirs = unit(m.positions);
  const QualityReport q = measure_quality(m.positions, m.normals, dirs, &mesh);
  EXPECT_EQ(q.surfels, m.size());
  EXPECT_EQ(q.mapped, m.size());
  EXPECT_EQ(q.folded, 0u);
  ASSERT_TRUE(q.mesh.has_value());
  EXPECT_EQ(q.mesh->flipped, 0u);
  // A sphere of radius 10 scaled to 1: similar triangles (up to the file's 7-digit coordinates).
  EXPECT_LT(q.mesh->angle_distortion_mean, 1e-3); // degrees
  EXPECT_NEAR(q.mesh->area_distortion_mean, 1.0, 1e-5);
  EXPECT_NEAR(q.mesh->area_distortion_p95, 1.0, 1e-5);
}

TEST(Quality, MirroredSphereFlipsEverything) {
  const SurfelCloud m = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  const TriangleMesh mesh = read_off(mapping_test::test_model("sphere.off"));
  std::vector<Vec3> dirs = unit(m.positions);
  for (Vec3& d : dirs) d.x = -d.x; // a reflection reverses every orientation
  const QualityReport q = measure_quality(m.positions, m.normals, dirs, &mesh);
  EXPECT_EQ(q.mesh->flipped, mesh.triangles.size());
  EXPECT_DOUBLE_EQ(q.mesh->flipped_fraction, 1.0);
  EXPECT_GT(q.folded, m.size() * 9 / 10);
  EXPECT_LT(q.mesh->angle_distortion_mean, 1e-3); // reflections keep angles
}

TEST(Quality, LocalFoldIsFoundAndUnmappedSurfelsAreCounted) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(3000);
  std::vector<Vec3> dirs = m.positions;
  // Fold a cap: reflect the directions with z > 0.9 through the plane x = 0.
  for (Vec3& d : dirs)
    if (d.z > 0.9) d.x = -d.x;
  dirs[5] = Vec3(std::nan(""), 0, 0);
  const QualityReport q = measure_quality(m.positions, m.normals, dirs);
  EXPECT_EQ(q.mapped, m.size() - 1);
  EXPECT_GT(q.folded, 100u); // the cap (about 150 surfels) folds
  EXPECT_LT(q.folded, 400u);
}

TEST(Quality, AreaDistortionOfAStretch) {
  // Two triangles of equal area on the surface; on the "sphere" one is 4x the other.
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  const std::vector<Vec3> normals(4, Vec3(0, 0, 1));
  const std::vector<Vec3> dirs = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {3, 3, 0}};
  const MeshQuality q = measure_mesh_quality(mesh, normals, dirs);
  EXPECT_EQ(q.flipped, 0u);
  // shares: surface 1/2, 1/2; image 0.5/3.0 and 2.5/3.0 -> ratios 1/3 and 5/3 -> 3 and 5/3
  EXPECT_NEAR(q.area_distortion_mean, (3.0 + 5.0 / 3.0) / 2.0, 1e-12);
}

// A vertex at the midpoint of the opposite side, up to 6-digit rounding (as two of
// triceratops' triangles): no orientation to flip, no angles or area to distort.
TEST(Quality, DegenerateTrianglesAreNotMeasured) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0.000001, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 3, 1}};
  const std::vector<Vec3> normals(4, Vec3(0, 0, 1));
  // On the plane z = 1 (tangent to the sphere) the image keeps the real triangle and turns the
  // flat one over.
  const std::vector<Vec3> dirs = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {0.5, -0.1, 1}};
  const MeshQuality q = measure_mesh_quality(mesh, normals, dirs);
  EXPECT_EQ(q.degenerate, 1u);
  EXPECT_EQ(q.flipped, 0u);
  EXPECT_DOUBLE_EQ(q.flipped_fraction, 0.0);
  EXPECT_LT(q.angle_distortion_p95, 1e-9);
  EXPECT_NEAR(q.area_distortion_mean, 1.0, 1e-12);
  // Lifted a little off the side, the same triangle is measured and flips.
  mesh.vertices[3].y = 0.0001;
  const MeshQuality lifted = measure_mesh_quality(mesh, normals, dirs);
  EXPECT_EQ(lifted.degenerate, 0u);
  EXPECT_EQ(lifted.flipped, 1u);
  EXPECT_DOUBLE_EQ(lifted.flipped_fraction, 0.5);
}

// Two surfels on one direction (a limb crowded below the precision of the stored angles): the
// triangle between them has no area on the sphere, neither kept nor flipped, and the map is not
// one-to-one there.
TEST(Quality, CollapsedTrianglesAndCoincidentSurfelsAreCounted) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  const std::vector<Vec3> normals(4, Vec3(0, 0, 1));
  std::vector<Vec3> dirs = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  for (Vec3& d : dirs) d = glm::normalize(d);
  const MeshQuality kept = measure_mesh_quality(mesh, normals, dirs);
  EXPECT_EQ(kept.collapsed, 0u);
  EXPECT_EQ(kept.flipped, 0u);
  dirs[3] = dirs[1];
  const MeshQuality q = measure_mesh_quality(mesh, normals, dirs);
  EXPECT_EQ(q.collapsed, 1u);
  EXPECT_EQ(q.flipped, 0u);
  const QualityReport r = measure_quality(mesh.vertices, normals, dirs);
  EXPECT_EQ(r.coincident, 2u);
  EXPECT_EQ(r.mapped, 4u);
  dirs[2] = Vec3(std::nan(""), 0.0, 0.0); // unmapped surfels are not compared
  dirs.push_back(dirs[2]);
  EXPECT_EQ(measure_quality(std::vector<Vec3>(5, Vec3(0.0)), std::vector<Vec3>(5, Vec3(0, 0, 1)), dirs).coincident, 2u);
  const SurfelCloud sphere = mapping_test::fibonacci_sphere(500);
  EXPECT_EQ(measure_quality(sphere.positions, sphere.normals, unit(sphere.positions)).coincident, 0u);
  // A duplicate surfel shares its twin's direction rightly: not counted when positions are given.
  const std::vector<Vec3> twins = {{0, 0, 1}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Vec3> one_place = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_EQ(coincident_directions(twins), 2u);
  EXPECT_EQ(coincident_directions(twins, one_place), 0u);
  EXPECT_EQ(coincident_directions(twins, mesh.vertices), 2u);
  EXPECT_THROW((void)coincident_directions(twins, sphere.positions), levelset::Error);
}

TEST(Quality, MeshOfAnotherSizeIsRejected) {
  const TriangleMesh mesh = read_off(mapping_test::test_model("sphere.off"));
  EXPECT_THROW((void)measure_mesh_quality(mesh, {}, std::vector<Vec3>(3)), levelset::Error);
}

// A NaN direction (a NaN stored angle) leaves its triangles unmeasured: the distortions are
// those of the others, never NaN and never below 1.
TEST(Quality, NonFiniteDirectionsAreNotMeasured) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  const std::vector<Vec3> normals(4, Vec3(0, 0, 1));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const MeshQuality one = measure_mesh_quality(mesh, normals, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {nan, 1, 0}});
  EXPECT_EQ(one.unmapped, 1u);
  EXPECT_DOUBLE_EQ(one.area_distortion_mean, 1.0); // the one triangle left has all the area on both
  EXPECT_TRUE(std::isfinite(one.angle_distortion_mean));
  const MeshQuality none = measure_mesh_quality(mesh, normals, std::vector<Vec3>(4, Vec3(nan)));
  EXPECT_EQ(none.unmapped, 2u);
  EXPECT_DOUBLE_EQ(none.area_distortion_mean, 1.0);
  EXPECT_DOUBLE_EQ(none.area_distortion_p95, 1.0);
}
