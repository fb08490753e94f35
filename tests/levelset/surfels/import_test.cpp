// Import: meshes keep their vertex order; point clouds get outward normals by propagation, also
// on shapes that are not star-shaped, where "away from the centroid" points inwards.
#include "levelset/surfels/import.h"

#include "levelset/base/error.h"
#include "levelset/surfels/mesh.h"
#include "levelset/surfels/xyzn.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace levelset;
using namespace levelset::surfels;

TEST(Import, PointCloudNormalsAreOutwardOnAShapeThatIsNotStarShaped) {
  const mapping_test::MeshedModel horseshoe = mapping_test::horseshoe(1.2);
  const std::vector<Vec3>& p = horseshoe.surfels.positions;
  const std::vector<Vec3>& truth = horseshoe.surfels.normals;
  Vec3 centroid(0.0);
  for (const Vec3& x : p) centroid += x;
  centroid /= double(p.size());
  std::size_t facing_the_centroid = 0;
  for (std::size_t i = 0; i < p.size(); ++i) facing_the_centroid += glm::dot(truth[i], p[i] - centroid) < 0.0;
  ASSERT_GT(facing_the_centroid, p.size() / 10); // the inner side of the bend

  const std::vector<Vec3> n = estimate_normals(p);
  ASSERT_EQ(n.size(), p.size());
  std::size_t inward = 0, off = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(glm::length(n[i]), 1.0, 1e-9);
    inward += glm::dot(n[i], truth[i]) < -0.5;
    off += glm::dot(n[i], truth[i]) < 0.9;
  }
  EXPECT_EQ(inward, 0u);
  // The planes are off only at the tips, where the latitude-longitude sampling puts a ring's
  // 12 nearest neighbours on an arc of the ring.
  EXPECT_LT(off, p.size() / 30);
}

TEST(Import, OffKeepsTheVertexOrderAndGetsAreaWeightedNormals) {
  const SurfelCloud cloud = import_cloud(mapping_test::test_model("sphere.off"));
  const SurfelCloud reference = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  ASSERT_EQ(cloud.size(), reference.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(cloud.positions[i], reference.positions[i]);
    EXPECT_GT(glm::dot(cloud.normals[i], reference.normals[i]), 0.99);
    EXPECT_GT(cloud.radii[i], 0.0);
  }
}

TEST(Import, ObjThroughAssimpGetsOutwardNormals) {
  const auto path = std::filesystem::temp_directory_path() / ("surfeltex_import_test_" + std::to_string(::getpid()) + ".obj");
  {
    std::ofstream obj(path);
    obj << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  }
  const SurfelCloud tetrahedron = import_cloud(path);
  std::filesystem::remove(path);
  ASSERT_EQ(tetrahedron.size(), 4u); // corners shared by faces merged
  const Vec3 centre(0.25);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_GT(glm::dot(tetrahedron.normals[i], tetrahedron.positions[i] - centre), 0.0);
  EXPECT_THROW((void)import_cloud("/nonexistent/model.obj"), levelset::Error);
}
