// The PLY writer and reader: every field round trips exactly (binary and ASCII, float and
// double), models with a parameterization and a mapping survive SFL -> PLY -> model, the
// header carries the names other tools read, malformed files fail with file and place.
#include "levelset/surfels/ply.h"

#include "levelset/base/error.h"
#include "levelset/surfels/sfl_bridge.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

using namespace levelset;
using namespace levelset::surfels;

namespace {

/// Values that only an exact writer keeps: thirds, tiny and huge floats, -0, all flag bits.
SurfelTable awkward_table(bool double_precision) {
  SurfelTable t;
  t.double_precision = double_precision;
  const double third = double_precision ? 1.0 / 3.0 : double(1.0f / 3.0f);
  for (int i = 0; i < 5; ++i) {
    const double s = double(i) - 2.0;
    t.positions.emplace_back(third * s, double(std::numeric_limits<float>::min()) * (i + 1), -0.0 + 1e30f * float(i));
    t.normals.emplace_back(double(0.6f), double(-0.8f), double(std::numeric_limits<float>::denorm_min()) * i);
    t.radii.push_back(double_precision ? 0.1 * (i + 1) : double(0.1f * float(i + 1)));
    t.colours.push_back({std::uint8_t(50 * i), 255, 0, std::uint8_t(255 - i)});
    t.uvs.emplace_back(double(0.1f * float(i)), double(1.0f - 0.3f * float(i)));
    t.theta_phi.emplace_back(double(3.14159274f / float(i + 1)), double(-1.0f / 7.0f * float(i)));
    t.flags.push_back(0x80000000u | (std::uint32_t(i % 8) << 28) | 0x0abcdefu * std::uint32_t(i));
  }
  t.textures = {"earth.jpg", "", "eye retina.jpg"};
  return t;
}

void expect_same(const SurfelTable& a, const SurfelTable& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(a.positions[i][k]), std::bit_cast<std::uint64_t>(b.positions[i][k])) << i;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(a.normals[i][k]), std::bit_cast<std::uint64_t>(b.normals[i][k])) << i;
    }
    EXPECT_EQ(a.radii[i], b.radii[i]) << i;
  }
  EXPECT_EQ(a.colours, b.colours);
  EXPECT_EQ(a.uvs, b.uvs);
  EXPECT_EQ(a.theta_phi, b.theta_phi);
  EXPECT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.textures, b.textures);
  EXPECT_EQ(a.double_precision, b.double_precision);
}

void expect_bad(const std::string& bytes, const std::string& what) {
  try {
    (void)parse_ply(bytes, "t.ply");
    FAIL() << "accepted: " << bytes.substr(0, 200);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.context().file, "t.ply");
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

std::filesystem::path temp_dir() {
  const auto dir = std::filesystem::temp_directory_path() / ("surfeltex_ply_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

const std::string kHeader = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                            "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n";

} // namespace

TEST(Ply, EveryFieldRoundTripsExactly) {
  for (const bool double_precision : {false, true})
    for (const PlyEncoding encoding : {PlyEncoding::Binary, PlyEncoding::Ascii}) {
      SCOPED_TRACE(std::string(double_precision ? "double " : "float ") +
                   (encoding == PlyEncoding::Ascii ? "ascii" : "binary"));
      const SurfelTable table = awkward_table(double_precision);
      const std::string bytes = ply_bytes(table, encoding);
      expect_same(parse_ply(bytes, "t.ply"), table);
      EXPECT_EQ(ply_bytes(parse_ply(bytes, "t.ply"), encoding), bytes); // and writes the same bytes again
    }
}

TEST(Ply, HeaderUsesTheNamesOtherToolsRead) {
  const std::string bytes = ply_bytes(awkward_table(false), PlyEncoding::Binary);
  const std::string header = bytes.substr(0, bytes.find("end_header\n"));
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(header.find("comment texture 0 earth.jpg\n"), std::string::npos);
  EXPECT_NE(header.find("comment texture 2 eye retina.jpg\n"), std::string::npos);
  EXPECT_NE(header.find("comment TextureFile earth.jpg\ncomment TextureFile -\ncomment TextureFile eye retina.jpg\n"),
            std::string::npos);
  EXPECT_NE(header.find("element vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                        "property float nx\nproperty float ny\nproperty float nz\n"
                        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
                        "property float radius\nproperty float texture_u\nproperty float texture_v\n"
                        "property uchar texture_id\nproperty float theta\nproperty float phi\n"
                        "property uint sfl_flags\n"),
            std::string::npos)
      << header;
  // 6 floats, 4 colour bytes, radius, 2 + 2 floats, 1 byte ID, 1 uint: 53 bytes per surfel.
  EXPECT_EQ(bytes.size() - (header.size() + 11), 5u * 53u);
  // The texture ID byte (after 10 floats and the 4 colour bytes) is FLAGS bits 28-30 of surfel 3.
  EXPECT_EQ(std::uint8_t(bytes[header.size() + 11 + 3 * 53 + 40]), 3u);
}

TEST(Ply, OptionalFieldsAreLeftOut) {
  SurfelTable t;
  t.positions = {{0, 0, 0}, {1, 0, 0}};
  t.normals = {{0, 0, 1}, {0, 0, 1}};
  t.radii = {0.5, 0.25};
  const std::string bytes = ply_bytes(t, PlyEncoding::Ascii);
  EXPECT_EQ(bytes.find("red"), std::string::npos);
  EXPECT_EQ(bytes.find("theta"), std::string::npos);
  EXPECT_EQ(bytes.find("flags"), std::string::npos);
  EXPECT_NE(bytes.find("end_header\n0 0 0 0 0 1 0.5\n1 0 0 0 0 1 0.25\n"), std::string::npos) << bytes;
  expect_same(parse_ply(bytes, "t.ply"), t);
}

TEST(Ply, AliasesBigEndianAndOtherElementsAreRead) {
  // s/t texture coordinates, a uchar count list element before the vertices, big-endian doubles.
  std::string bytes = "ply\nformat binary_big_endian 1.0\ncomment made by hand\nelement camera 1\n"
                      "property list uchar int junk\nelement vertex 1\n";
  for (const char* name : {"x", "y", "z", "nx", "ny", "nz", "s", "t"}) bytes += std::string("property double ") + name + "\n";
  bytes += "element face 0\nproperty list uchar int vertex_indices\nend_header\n";
  bytes += std::string("\x02\x00\x00\x00\x07\x00\x00\x00\x08", 9);
  for (double v : {1.5, -2.0, 3.25, 0.0, 1.0, 0.0, 0.125, 0.75})
    for (int b = 7; b >= 0; --b) bytes.push_back(char((std::bit_cast<std::uint64_t>(v) >> (8 * b)) & 0xff));
  const SurfelTable t = parse_ply(bytes, "t.ply");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t.positions[0], Vec3(1.5, -2.0, 3.25));
  EXPECT_EQ(t.normals[0], Vec3(0, 1, 0));
  ASSERT_EQ(t.uvs.size(), 1u);
  EXPECT_EQ(t.uvs[0], Vec2(0.125, 0.75));
  EXPECT_TRUE(t.double_precision);
  EXPECT_TRUE(t.theta_phi.empty());
}

TEST(Ply, MalformedFilesNameTheFileAndPlace) {
  expect_bad("", "does not start with 'ply'");
  expect_bad("ply\nformat ascii 1.0\nelement vertex 1\n", "ends before end_header");
  expect_bad("ply\nformat xml 1.0\nend_header\n", "unknown format");
  expect_bad("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element");
  expect_bad("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", "unknown property type");
  expect_bad("ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no vertex element");
  expect_bad(kHeader + "property float zz\nend_header\n0 0 0 0 0 1 x\n", "expected a number");
  expect_bad(kHeader + "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n0 0 0 0 0 1 300 0 0\n",
             "integer out of range");
  expect_bad(kHeader + "end_header\n0 0 0 0 0\n", "claims 1 records");
  const std::string face_first = "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n" +
                                 kHeader.substr(kHeader.find("element vertex"));
  expect_bad(face_first + "end_header\n3 0 0\n0 0 0 0 0 1\n", "ends inside the data");
  expect_bad(kHeader + "end_header\nnan 0 0 0 0 1\n", "not finite");
  expect_bad(kHeader + "property list uchar int bad\nend_header\n0 0 0 0 0 1 0\n", "list property");
  expect_bad("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n", "no property 'y'");
}

TEST(Ply, CountsTheDataCannotHoldAreRejectedBeforeAllocating) {
  std::string bytes = ply_bytes(awkward_table(false), PlyEncoding::Binary);
  const std::string huge = "element vertex 5000000000000\n";
  bytes.replace(bytes.find("element vertex 5\n"), 17, huge);
  expect_bad(bytes, "claims 5000000000000 records");
}

TEST(Ply, TruncatedBinaryDataGivesTheByteOffset) {
  const std::string bytes = ply_bytes(awkward_table(false), PlyEncoding::Binary);
  // Three bytes short of five records: the count check finds that before reading.
  try {
    (void)parse_ply(bytes.substr(0, bytes.size() - 3), "t.ply");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("t.ply"), std::string::npos);
    EXPECT_TRUE(e.context().byte_offset.has_value()) << e.what();
  }
}

TEST(Ply, ModelsKeepTheirParameterizationAndMapping) {
  // A model with every field surfeltex writes, SFL scene -> PLY file -> model.
  SurfelCloud cloud;
  for (int i = 0; i < 6; ++i) {
    const double a = 1.047 * i;
    cloud.positions.emplace_back(std::cos(a), std::sin(a), 0.1 * i);
    cloud.normals.emplace_back(std::cos(a), std::sin(a), 0.0);
    cloud.radii.push_back(0.3);
  }
  LoadedModel model{.scene = scene_from_cloud(cloud), .cloud = cloud, .textures = {"earth.jpg"}};
  store_directions(model.scene, cloud.normals);
  const std::vector<std::uint8_t> ids = {0, 0, 1, 1, 0, 7};
  std::vector<Vec2> uvs;
  std::vector<Vec3> colours;
  for (int i = 0; i < 6; ++i) {
    uvs.emplace_back(0.1 * i, 0.9 - 0.1 * i);
    colours.emplace_back(i / 5.0, 0.5, 1.0);
  }
  store_texture_mapping(model.scene, ids, uvs, colours);
  model.cloud = cloud_from_scene(model.scene);
  const SurfelTable table = table_from_model(model);
  ASSERT_EQ(table.theta_phi.size(), 6u);
  ASSERT_EQ(table.flags.size(), 6u);
  EXPECT_EQ(table.flags[5] >> 28, 0xfu); // ID 7 and the mapped bit

  const auto dir = temp_dir();
  for (const PlyEncoding encoding : {PlyEncoding::Binary, PlyEncoding::Ascii}) {
    const auto path = dir / "model.ply";
    save_model(model, path, {.encoding = encoding});
    EXPECT_TRUE(ply_has_parameterization(path));
    const LoadedModel back = load_model(path);
    EXPECT_TRUE(has_directions(back.scene));
    EXPECT_EQ(stored_directions(back.scene), stored_directions(model.scene));
    EXPECT_EQ(stored_texture_uvs(back.scene), stored_texture_uvs(model.scene));
    EXPECT_EQ(back.cloud.positions, model.cloud.positions);
    EXPECT_EQ(back.cloud.colours, model.cloud.colours);
    expect_same(table_from_model(back), table);
  }
  // The extension picks the format; --format forces it.
  save_model(model, dir / "model.sfl");
  EXPECT_FALSE(ply_has_parameterization(dir / "model.sfl"));
  save_model(model, dir / "forced.sfl", {.format = ModelFormat::Ply});
  EXPECT_TRUE(ply_has_parameterization(dir / "forced.sfl"));
  std::filesystem::remove_all(dir);
}

TEST(Ply, FormatNamesComeFromTheTable) {
  EXPECT_EQ(model_format_from_string("ply"), ModelFormat::Ply);
  EXPECT_EQ(resolved_format(ModelFormat::Auto, "a/B.PLY"), ModelFormat::Ply);
  EXPECT_EQ(resolved_format(ModelFormat::Auto, "a/b.sfl"), ModelFormat::Sfl);
  EXPECT_THROW((void)model_format_from_string("obj"), Error);
}
