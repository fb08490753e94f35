// Golden files written by the original library: canonical dump, byte-exact rewrite.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sfl/sfl.h"
#include "test_util.h"

namespace {

using sfl_test::golden_files;
using sfl_test::read_bytes;
using sfl_test::read_text;

TEST(Golden, FilesArePresent) {
  // tests/data: the 4 files of sfl/ and the 8 models of models-sfl/.
  auto files = golden_files();
  EXPECT_GE(files.size(), 12u);
}

TEST(Golden, DumpMatchesTheOriginalLibraryByteForByte) {
  int compared = 0;
  for (const auto& f : golden_files()) {
    auto dump_path = f;
    dump_path.replace_extension(".dump.txt");
    if (!std::filesystem::exists(dump_path)) continue;
    std::string expected = read_text(dump_path);
    EXPECT_EQ(sfl::dump_bytes(read_bytes(f)), expected) << f;
    EXPECT_EQ(sfl::dump(sfl::read_file(f)), expected) << f;
    std::string streamed;
    sfl::dump_file(f, [&](std::string_view piece) { streamed.append(piece); });
    EXPECT_EQ(streamed, expected) << f;
    ++compared;
  }
  EXPECT_GE(compared, 7);  // 4 in sfl/, 3 in models-sfl/
}

TEST(Golden, RewriteGivesIdenticalBytes) {
  for (const auto& f : golden_files()) {
    auto bytes = read_bytes(f);
    sfl::Scene scene = sfl::read_memory(bytes, f.string());
    EXPECT_TRUE(sfl::write_memory(scene) == bytes) << f;
  }
}

TEST(Golden, ReadWriteReadGivesTheSameScene) {
  for (const auto& f : golden_files()) {
    sfl::Scene a = sfl::read_file(f);
    sfl::Scene b = sfl::read_memory(sfl::write_memory(a));
    EXPECT_TRUE(a == b) << f;
  }
}

TEST(Golden, WriteFileGivesIdenticalBytes) {
  auto dir = sfl_test::temp_dir("golden_write");
  for (const auto& f : golden_files()) {
    auto out = dir / f.filename();
    sfl::write_file(out, sfl::read_file(f));
    EXPECT_TRUE(read_bytes(out) == read_bytes(f)) << f;
  }
  std::filesystem::remove_all(dir);
}

TEST(Golden, MinimalPositionsValues) {
  sfl::Scene s = sfl::read_file(sfl_test::test_data() / "sfl/minimal_positions.sfl");
  ASSERT_EQ(s.sets.size(), 1u);
  const auto& r = s.sets[0].default_resolution();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.positions()[1], (sfl::Vec3f{1, 2, 3}));
  EXPECT_EQ(r.positions()[2], (sfl::Vec3f{-1.5f, 0.25f, 1e10f}));
  EXPECT_TRUE(r.normals().empty());
  EXPECT_EQ(s.sets[0].identifier_or_default(0), "surfelSet00");
  EXPECT_FALSE(s.header.title.has_value());
  EXPECT_EQ(s.sets[0].stored_layout()->surfel_size, 12u);
}

TEST(Golden, MultiSetContents) {
  sfl::Scene s = sfl::read_file(sfl_test::test_data() / "sfl/multi_set.sfl");
  ASSERT_EQ(s.sets.size(), 3u);
  EXPECT_EQ(*s.header.title, "three objects");
  EXPECT_EQ(*s.sets[0].identifier, "points");
  EXPECT_EQ((*s.sets[0].transform)[3], 10.0f);
  EXPECT_EQ(s.sets[1].properties().normal_compression(), sfl::NormalCompression::Cubic16);
  EXPECT_EQ(s.sets[1].properties().color_model(), sfl::ColorModel::Rgb);
  EXPECT_FALSE(s.sets[2].identifier.has_value());
  EXPECT_EQ(s.sets[2].identifier_or_default(2), "surfelSet02");
  EXPECT_EQ(s.sets[2].properties().color_model(), sfl::ColorModel::L);
  const auto& r2 = s.sets[2].default_resolution();
  EXPECT_EQ(r2.diffuse_colors()[0], (sfl::Rgba8{100, 100, 100, 255}));
  EXPECT_EQ(r2.flags()[1], 2u);
  EXPECT_EQ(r2.texture_uvs()[0], (sfl::Vec2f{0, 1}));
  // Compressed normals decode to unit length (within the cubic-16 quantisation).
  for (const sfl::Vec3f& n : s.sets[1].default_resolution().normals()) {
    float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    EXPECT_NEAR(len, 1.0f, 1e-5f);
  }
}

TEST(Golden, MultiResolution) {
  sfl::Scene s = sfl::read_file(sfl_test::test_data() / "sfl/multi_resolution.sfl");
  const auto& set = s.sets.at(0);
  ASSERT_EQ(set.resolutions().size(), 3u);
  EXPECT_EQ(set.resolutions()[0].size(), 16u);
  EXPECT_EQ(set.resolutions()[1].size(), 4u);
  EXPECT_EQ(set.resolutions()[2].size(), 1u);
  EXPECT_EQ(set.res0(), 0u);
  EXPECT_EQ(&set.default_resolution(), &set.resolutions()[0]);
}

TEST(Golden, ModelsMatchTheirTextSource) {
  // models-sfl/X.sfl were made from models/X.xyzn: positions agree to float precision.
  for (const char* name : {"sphere", "spot", "bunny_coarse"}) {
    sfl::Scene s = sfl::read_file(sfl_test::test_data() / "models-sfl" / (std::string(name) + ".sfl"));
    std::ifstream txt(sfl_test::test_data() / "models" / (std::string(name) + ".xyzn"));
    const auto& r = s.sets.at(0).default_resolution();
    std::string line;
    std::size_t i = 0;
    while (std::getline(txt, line) && i < r.size()) {
      double x, y, z, nx, ny, nz, rad;
      ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf %lf %lf %lf %lf", &x, &y, &z, &nx, &ny, &nz, &rad), 7);
      EXPECT_EQ(r.positions()[i].x, static_cast<float>(x));
      EXPECT_EQ(r.radii()[i], static_cast<float>(rad));
      EXPECT_NEAR(r.normals()[i].y, ny / std::sqrt(nx * nx + ny * ny + nz * nz), 3e-4);
      ++i;
    }
    EXPECT_EQ(i, r.size()) << name;
  }
}

}  // namespace
