// The in-memory API (columns, properties, generic access), streaming reader/writer,
// atomic file writes and the error style.
#include <gtest/gtest.h>

#include <cmath>

#include "sfl/sfl.h"
#include "test_util.h"

namespace {

using sfl::Property;

TEST(Api, BuildASceneFromScratch) {
  sfl::Scene s = sfl::make_scene(
      sfl::PropertySet({Property::Position, Property::Normal, Property::Radius}), 4);
  sfl::Resolution& r = s.sets[0].mutable_default_resolution();
  ASSERT_EQ(r.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    r.mutable_positions()[i] = {float(i), 0, 0};
    r.mutable_normals()[i] = {0, 0, 1};
    r.mutable_radii()[i] = 0.5f;
  }
  sfl::Scene back = sfl::read_memory(sfl::write_memory(s));
  // Same content (the read scene also remembers the file's entry order and layout).
  EXPECT_EQ(sfl::dump(back), sfl::dump(s));
  EXPECT_EQ(back.sets[0].default_resolution().positions()[3], (sfl::Vec3f{3, 0, 0}));
  EXPECT_EQ(back.sets[0].stored_layout()->surfel_size, 28u);
  EXPECT_EQ(back.total_surfels(), 4u);
}

TEST(Api, AddTextureAndColourToAModelWithout) {
  sfl::Scene s = sfl::read_file(sfl_test::test_data() / "sfl/multi_resolution.sfl");
  sfl::SurfelSet& set = s.sets[0];
  ASSERT_EQ(set.properties().color_model(), sfl::ColorModel::None);
  set.add_property(Property::TextureUv);
  set.add_property(Property::DiffuseColor);
  EXPECT_EQ(set.properties().color_model(), sfl::ColorModel::Rgba);  // chosen when there is none
  for (sfl::Resolution& r : set.mutable_resolutions()) {
    ASSERT_TRUE(r.has(Property::TextureUv));
    EXPECT_EQ(r.diffuse_colors()[0], (sfl::Rgba8{0, 0, 0, 255}));  // defaults
    for (std::size_t i = 0; i < r.size(); ++i) {
      r.mutable_texture_uvs()[i] = {0.25f, float(i)};
      r.mutable_diffuse_colors()[i] = {10, 20, 30, 40};
    }
  }
  sfl::Scene back = sfl::read_memory(sfl::write_memory(s));
  const auto& r0 = back.sets[0].resolutions()[0];
  EXPECT_EQ(r0.texture_uvs()[3], (sfl::Vec2f{0.25f, 3}));
  EXPECT_EQ(r0.diffuse_colors()[3], (sfl::Rgba8{10, 20, 30, 40}));
  EXPECT_EQ(r0.positions()[0], s.sets[0].resolutions()[0].positions()[0]);
  // An existing colour model is kept.
  sfl::Scene t = sfl::read_file(sfl_test::test_data() / "sfl/ps3d_typical.sfl");
  t.sets[0].add_property(Property::SpecularColor);
  EXPECT_EQ(t.sets[0].properties().color_model(), sfl::ColorModel::Rgb);
  EXPECT_EQ(t.sets[0].default_resolution().diffuse_colors()[0],
            sfl::read_file(sfl_test::test_data() / "sfl/ps3d_typical.sfl")
                .sets[0].default_resolution().diffuse_colors()[0]);
}

TEST(Api, GenericAccessAndConversions) {
  sfl::Scene s = sfl::make_scene(
      sfl::PropertySet({Property::Position, Property::Shininess, Property::CameraXy, Property::Flags}), 2);
  sfl::Resolution& r = s.sets[0].mutable_default_resolution();
  r.set_value(Property::Shininess, 0, 0, 127.5);  // rounded half-up and clamped
  r.set_value(Property::Shininess, 1, 0, 300);
  r.set_value(Property::CameraXy, 0, 1, 65534.5);
  r.set_value(Property::CameraXy, 1, 0, -3);
  r.set_value(Property::Flags, 1, 0, 0x400);
  r.set_value(Property::Position, 1, 2, 1e39);  // overflows f32 to infinity
  EXPECT_EQ(r.value(Property::Shininess, 0), 128);
  EXPECT_EQ(r.value(Property::Shininess, 1), 255);
  EXPECT_EQ(r.camera_xy()[0].y, 65535);
  EXPECT_EQ(r.camera_xy()[1].x, 0);
  EXPECT_EQ(r.flags()[1], 0x400u);
  EXPECT_TRUE(std::isinf(r.positions()[1].z));
  // Absent properties read as their defaults: 0, alpha 255.
  EXPECT_EQ(r.value(Property::Radius, 0), 0);
  EXPECT_EQ(r.value(Property::DiffuseColor, 0, 3), 255);
  EXPECT_TRUE(r.radii().empty());
  EXPECT_THROW(r.mutable_radii(), sfl::Error);
  EXPECT_THROW(r.column<float>(Property::Position), sfl::Error);  // wrong element type
  sfl::ColumnView v = r.view(Property::Position);
  EXPECT_EQ(v.components, 3u);
  EXPECT_EQ(v.size, 2u);
  EXPECT_EQ(v.get(1, 2), INFINITY);
  EXPECT_EQ(r.column<sfl::Vec3f>(Property::Position).data(), r.positions().data());
}

TEST(Api, StreamingReaderGivesTheSameSurfelsChunkByChunk) {
  auto path = sfl_test::test_data() / "models-sfl/spot.sfl";
  sfl::Scene whole = sfl::read_file(path);
  sfl::StreamReader reader(path);
  ASSERT_EQ(reader.structure().sets.size(), 1u);
  EXPECT_EQ(reader.structure().sets[0].resolutions()[0].size(), 0u);  // metadata only
  std::size_t n = reader.num_surfels(0, 0);
  ASSERT_EQ(n, whole.sets[0].default_resolution().size());
  const sfl::Resolution& all = whole.sets[0].default_resolution();
  sfl::Resolution chunk;
  std::size_t seen = 0;
  for (std::size_t first = 0; first < n; first += 777) {
    std::size_t got = reader.read(0, 0, first, 777, chunk);
    ASSERT_EQ(got, std::min<std::size_t>(777, n - first));
    for (std::size_t i = 0; i < got; ++i) {
      EXPECT_EQ(chunk.positions()[i], all.positions()[first + i]);
      EXPECT_EQ(chunk.normal_codes()[i], all.normal_codes()[first + i]);
      EXPECT_EQ(chunk.diffuse_colors()[i], all.diffuse_colors()[first + i]);
    }
    seen += got;
  }
  EXPECT_EQ(seen, n);
  EXPECT_EQ(reader.read(0, 0, n + 5, 10, chunk), 0u);
}

TEST(Api, StreamingReaderRepeatsTheLastDecodableNormalAcrossChunks) {
  // An undecodable cubic code (face 7) repeats the normal before it, also when it is
  // the first surfel of a chunk and the normal before it lies chunks back.
  auto dir = sfl_test::temp_dir("stream_normals");
  const std::size_t n = 1000;
  sfl::Scene s = sfl::make_scene(
      sfl::PropertySet({Property::Position, Property::Normal}, sfl::NormalCompression::Cubic16), n);
  std::vector<std::uint32_t> codes(n);
  for (std::size_t i = 0; i < n; ++i)
    codes[i] = sfl::encode_normal(sfl::NormalCompression::Cubic16, std::cos(0.01 * static_cast<double>(i)),
                                  std::sin(0.01 * static_cast<double>(i)), 0.3);
  for (std::size_t i = 0; i < 350; ++i) codes[100 + i] = 0xFFFF;  // 100..449 undecodable
  codes[0] = 0xFFFF;                                               // and the very first
  s.sets[0].mutable_default_resolution().set_normal_codes(sfl::NormalCompression::Cubic16, codes);
  sfl::write_file(dir / "n.sfl", s);
  const sfl::Scene whole = sfl::read_file(dir / "n.sfl");
  const auto expected = whole.sets[0].default_resolution().normals();
  EXPECT_EQ(expected[0], (sfl::Vec3f{0, 0, 0}));
  EXPECT_EQ(expected[449], expected[99]);
  const auto bytes = sfl_test::read_bytes(dir / "n.sfl");
  for (int source = 0; source < 2; ++source) {
    sfl::StreamReader reader = source ? sfl::StreamReader(dir / "n.sfl") : sfl::StreamReader(bytes, "n.sfl");
    sfl::Resolution chunk;
    for (std::size_t first = 0; first < n; first += 128) {
      std::size_t got = reader.read(0, 0, first, 128, chunk);
      for (std::size_t i = 0; i < got; ++i)
        ASSERT_EQ(chunk.normals()[i], expected[first + i]) << "surfel " << first + i;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Api, StreamingReaderDecodesOnlyTheAskedProperties) {
  auto path = sfl_test::test_data() / "sfl/ps3d_typical.sfl";
  const sfl::Scene whole = sfl::read_file(path);
  sfl::StreamReader reader(path);
  sfl::Resolution chunk;
  const Property only[] = {Property::Position, Property::TextureUv};  // the set has no uv
  ASSERT_EQ(reader.read(0, 0, 2, 5, chunk, only), 5u);
  EXPECT_EQ(chunk.columns(), std::vector<Property>{Property::Position});
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_EQ(chunk.positions()[i], whole.sets[0].default_resolution().positions()[2 + i]);
  ASSERT_EQ(reader.read(0, 0, 0, 3, chunk), 3u);  // the same chunk, now with every column
  EXPECT_EQ(chunk.columns().size(), 4u);
  EXPECT_EQ(chunk.diffuse_colors()[1], whole.sets[0].default_resolution().diffuse_colors()[1]);
}

TEST(Api, StreamingWriterMatchesWriteFile) {
  auto dir = sfl_test::temp_dir("stream_writer");
  sfl::Scene s = sfl::read_file(sfl_test::test_data() / "sfl/multi_set.sfl");
  for (auto& set : s.sets) {  // forget the file's entry order: both writers use the default
    set.entries = {};
    for (auto& r : set.mutable_resolutions()) r.entries = {};
  }
  s.header.entries = {};
  s.header.list_entries = {};
  sfl::write_file(dir / "whole.sfl", s);
  {
    sfl::StreamWriter w(dir / "streamed.sfl", s.header);
    for (const sfl::SurfelSet& set : s.sets) {
      w.begin_set(set);
      for (const sfl::Resolution& r : set.resolutions()) {
        w.begin_resolution();
        // Write in chunks of one surfel.
        for (std::size_t i = 0; i < r.size(); ++i) {
          sfl::Resolution one(set.properties(), 1);
          for (Property p : r.columns())
            for (std::size_t c = 0; c < sfl::property_components(p); ++c)
              one.set_value(p, 0, c, r.value(p, i, c));
          if (r.has(Property::Normal) && !r.normal_codes().empty())
            one.set_normal_codes(set.properties().normal_compression(), {r.normal_codes()[i]});
          w.write(one);
        }
        w.end_resolution();
      }
      w.end_set();
    }
    w.finish();
  }
  EXPECT_TRUE(sfl_test::read_bytes(dir / "whole.sfl") == sfl_test::read_bytes(dir / "streamed.sfl"));
  std::filesystem::remove_all(dir);
}

TEST(Api, FailedWriteLeavesTheOldFileAndNoTemporaryFile) {
  auto dir = sfl_test::temp_dir("atomic");
  auto target = dir / "model.sfl";
  sfl::Scene good = sfl::read_file(sfl_test::test_data() / "sfl/minimal_positions.sfl");
  sfl::write_file(target, good);
  auto before = sfl_test::read_bytes(target);
  sfl::Scene bad = good;
  bad.sets[0].set_stored_layout(sfl::RecordLayout{4, {{0, 0}}, true});  // position does not fit
  EXPECT_THROW(sfl::write_file(target, bad), sfl::Error);
  EXPECT_TRUE(sfl_test::read_bytes(target) == before);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  {
    sfl::StreamWriter w(dir / "abandoned.sfl", good.header);
    w.begin_set(good.sets[0]);
  }  // destroyed without finish(): nothing appears
  EXPECT_FALSE(std::filesystem::exists(dir / "abandoned.sfl"));
  EXPECT_THROW(sfl::write_file(dir / "no/such/folder/x.sfl", good), sfl::Error);
  std::filesystem::remove_all(dir);
}

TEST(Api, ErrorsNameFileOffsetAndExpectation) {
  try {
    sfl::read_file("/nonexistent/file.sfl");
    FAIL();
  } catch (const sfl::Error& e) {
    EXPECT_EQ(e.file(), "/nonexistent/file.sfl");
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/file.sfl: ", 0), 0u);
  }
  std::vector<std::uint8_t> junk(40, 0);
  try {
    sfl::read_memory(junk, "junk.sfl");
    FAIL();
  } catch (const sfl::Error& e) {
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_EQ(std::string(e.what()), "junk.sfl: not an SFL file: expected magic \"GFLF\" (byte 0)");
  }
}

TEST(Api, ValueSemantics) {
  sfl::Scene a = sfl::read_file(sfl_test::test_data() / "sfl/ps3d_typical.sfl");
  sfl::Scene b = a;
  b.sets[0].mutable_default_resolution().mutable_positions()[0].x = 42;
  EXPECT_NE(a.sets[0].default_resolution().positions()[0].x, 42);
  EXPECT_FALSE(a == b);
}

}  // namespace
