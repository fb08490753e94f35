// The OFF reader: polygons fan-triangulated, vertex order kept, malformed files rejected.
#include "levelset/surfels/mesh.h"

#include "levelset/base/error.h"
#include "levelset/surfels/xyzn.h"
#include "support/test_models.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace levelset;
using namespace levelset::surfels;

namespace {
std::string write_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path.string();
}
} // namespace

TEST(Mesh, ReadOffParsesAndRejects) {
  const TriangleMesh quad = read_off(write_file("q.off", "OFF\n# comment\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"));
  EXPECT_EQ(quad.triangles.size(), 2u); // fan-triangulated
  EXPECT_THROW((void)read_off(write_file("b1.off", "PLY\n")), levelset::Error);
  EXPECT_THROW((void)read_off(write_file("b2.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n")), levelset::Error);
  try {
    (void)read_off(write_file("b3.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"));
    FAIL() << "an index out of range was accepted";
  } catch (const levelset::Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.context().line, 6u); // the face line
    EXPECT_NE(std::string(e.what()).find("b3.off: line 6: "), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)read_off("/nonexistent.off"), levelset::Error);
  const TriangleMesh mesh = read_off(mapping_test::test_model("sphere.off"));
  const SurfelCloud m = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  EXPECT_EQ(mesh.vertices[7], m.positions[7]); // same vertex order as the .xyzn
}
