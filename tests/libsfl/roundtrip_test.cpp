// Read -> write -> read round trips of randomly generated scenes (seeded) and of
// things libsfl does not interpret (unknown tags, unknown property bits, padding).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "sfl/sfl.h"
#include "test_util.h"

namespace {

using sfl::ColorModel;
using sfl::NormalCompression;
using sfl::Property;

class Gen {
 public:
  explicit Gen(unsigned seed) : rng_(seed) {}
  std::uint32_t u32() { return static_cast<std::uint32_t>(rng_()); }
  std::size_t below(std::size_t n) { return n ? u32() % n : 0; }
  bool coin() { return u32() & 1; }
  /// Finite floats of all kinds (no NaN, which has no equality): normal, -0, denormal, inf.
  float f32() {
    switch (below(8)) {
      case 0: return -0.0f;
      case 1: return std::bit_cast<float>(u32() & 0x807FFFFFu);  // denormal
      case 2: return coin() ? INFINITY : -INFINITY;
      case 3: {
        float f = std::bit_cast<float>(u32());
        return std::isnan(f) ? 1.0f : f;
      }
      default: return std::uniform_real_distribution<float>(-100, 100)(rng_);
    }
  }
  std::string text() {
    std::string s(below(12), ' ');
    for (char& c : s) c = static_cast<char>(1 + below(255));  // any byte but NUL (Latin-1 passes)
    return s;
  }

 private:
  std::mt19937 rng_;
};

sfl::Vec3f unit(Gen& g) {
  float x = g.f32(), y = g.f32(), z = g.f32();
  float l = std::sqrt(x * x + y * y + z * z);
  if (!(l > 0) || !std::isfinite(l)) return {0, 0, 1};
  return {x / l, y / l, z / l};
}

/// Fills every column with random values valid for the colour model.
void fill(Gen& g, sfl::Resolution& r, ColorModel model) {
  for (Property p : r.columns()) {
    auto v = r.view(p);
    for (std::size_t i = 0; i < r.size(); ++i) {
      for (std::size_t c = 0; c < v.components; ++c) {
        switch (v.type) {
          case sfl::ScalarType::Float32: r.set_value(p, i, c, g.f32()); break;
          case sfl::ScalarType::UInt8: r.set_value(p, i, c, static_cast<double>(g.below(256))); break;
          case sfl::ScalarType::UInt16: r.set_value(p, i, c, static_cast<double>(g.below(65536))); break;
          case sfl::ScalarType::UInt32: r.set_value(p, i, c, static_cast<double>(g.u32())); break;
        }
      }
    }
  }
  if (r.has(Property::Normal))
    for (auto& n : r.mutable_normals()) n = unit(g);
  for (Property p : {Property::AmbientColor, Property::DiffuseColor, Property::SpecularColor}) {
    if (!r.has(p)) continue;
    for (sfl::Rgba8& c : r.mutable_column<sfl::Rgba8>(p)) {
      if (model == ColorModel::L || model == ColorModel::LA) c.g = c.b = c.r;
      if (model == ColorModel::L || model == ColorModel::Rgb || model == ColorModel::Yuv) c.a = 255;
    }
  }
}

sfl::Scene random_scene(unsigned seed) {
  Gen g(seed);
  sfl::Scene s;
  if (g.coin()) s.header.title = g.text();
  if (g.coin()) s.header.author = g.text();
  if (g.coin()) s.header.application = g.text();
  if (g.coin()) s.header.description = g.text();
  if (g.coin()) s.header.version = g.u32();
  if (g.coin()) s.header.date = g.text();
  if (g.coin()) s.header.right_vector = sfl::Vec3f{g.f32(), g.f32(), g.f32()};
  if (g.coin()) s.header.up_vector = sfl::Vec3f{g.f32(), g.f32(), g.f32()};
  if (g.coin()) s.header.back_vector = sfl::Vec3f{g.f32(), g.f32(), g.f32()};
  if (g.coin()) s.header.default_units = g.f32();
  if (g.coin()) {
    sfl::Mat4f m;
    for (float& x : m) x = g.f32();
    s.header.scene_camera_transform = m;
  }
  if (g.coin()) s.header.bounding_box = sfl::BoundingBox{{g.f32(), 0, 1}, {2, 3, g.f32()}};
  const ColorModel models[] = {ColorModel::None, ColorModel::L,  ColorModel::LA,  ColorModel::Rgb,
                               ColorModel::Rgba, ColorModel::Yuv, ColorModel::Yuva};
  std::size_t sets = g.below(5);
  for (std::size_t k = 0; k < sets; ++k) {
    sfl::PropertySet props;
    for (Property p : sfl::kAllProperties)
      if (g.below(3) == 0) props.add(p);
    if (g.below(4) == 0) props.add(Property::Position);
    props.set_normal_compression(static_cast<NormalCompression>(g.below(4)));
    props.set_color_model(models[g.below(7)]);
    sfl::SurfelSet set(props, 0);
    set.mutable_resolutions().clear();
    std::size_t nres = g.below(4);
    for (std::size_t r = 0; r < nres; ++r) fill(g, set.add_resolution(g.below(40)), props.color_model());
    if (g.coin()) set.identifier = g.text();
    if (g.coin()) {
      sfl::Mat4f m;
      for (float& x : m) x = g.f32();
      set.transform = m;
    }
    if (g.coin()) set.units = g.f32();
    if (g.coin()) set.bounding_box = sfl::BoundingBox{{1, 2, 3}, {g.f32(), 5, 6}};
    if (nres && g.coin()) set.res0_index = static_cast<std::uint32_t>(g.below(nres));
    for (std::size_t m = g.below(3); m-- > 0;)
      set.markers.push_back({g.u32(), g.f32(), g.f32()});
    for (std::size_t m = g.below(3); m-- > 0;) set.feature_relations.push_back({g.u32(), g.u32()});
    s.sets.push_back(std::move(set));
  }
  return s;
}

void expect_same_up_to_normal_coding(const sfl::Scene& a, const sfl::Scene& b) {
  ASSERT_EQ(a.sets.size(), b.sets.size());
  EXPECT_EQ(a.header.title, b.header.title);
  EXPECT_EQ(a.header.date, b.header.date);
  EXPECT_EQ(a.header.scene_camera_transform, b.header.scene_camera_transform);
  EXPECT_EQ(a.header.bounding_box, b.header.bounding_box);
  for (std::size_t s = 0; s < a.sets.size(); ++s) {
    const auto &sa = a.sets[s], &sb = b.sets[s];
    EXPECT_EQ(sa.properties(), sb.properties());
    EXPECT_EQ(sa.identifier, sb.identifier);
    EXPECT_EQ(sa.transform, sb.transform);
    EXPECT_EQ(sa.units, sb.units);
    EXPECT_EQ(sa.res0_index, sb.res0_index);
    EXPECT_EQ(sa.markers, sb.markers);
    EXPECT_EQ(sa.feature_relations, sb.feature_relations);
    ASSERT_EQ(sa.resolutions().size(), sb.resolutions().size());
    NormalCompression nc = sa.properties().normal_compression();
    for (std::size_t r = 0; r < sa.resolutions().size(); ++r) {
      const auto &ra = sa.resolutions()[r], &rb = sb.resolutions()[r];
      ASSERT_EQ(ra.size(), rb.size());
      ASSERT_EQ(ra.columns(), rb.columns());
      for (Property p : ra.columns()) {
        if (p == Property::Normal && nc != NormalCompression::None) {
          for (std::size_t i = 0; i < ra.size(); ++i) {
            sfl::Vec3f x = ra.normals()[i], y = rb.normals()[i];
            if (nc == NormalCompression::Icosahedral8) {
              EXPECT_EQ(y, sfl::Vec3f{});  // not implemented by the format: decodes to zero
            } else {
              float dot = x.x * y.x + x.y * y.y + x.z * y.z;
              EXPECT_GT(dot, nc == NormalCompression::Cubic16 ? 0.998f : 0.999999f);
            }
          }
          continue;
        }
        auto va = ra.view(p), vb = rb.view(p);
        for (std::size_t i = 0; i < ra.size(); ++i)
          for (std::size_t c = 0; c < va.components; ++c) {
            double x = va.get(i, c), y = vb.get(i, c);
            EXPECT_TRUE(x == y || (std::signbit(x) == std::signbit(y) && x == 0))
                << sfl::property_name(p) << " surfel " << i << ": " << x << " vs " << y;
            EXPECT_EQ(std::signbit(x), std::signbit(y));
          }
      }
    }
  }
}

TEST(RoundTrip, RandomScenes) {
  for (unsigned seed = 1; seed <= 150; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    sfl::Scene original = random_scene(seed);
    auto bytes = sfl::write_memory(original);
    sfl::Scene back = sfl::read_memory(bytes);
    expect_same_up_to_normal_coding(original, back);
    // What was read writes back to the very same bytes and reads to the same scene.
    auto again = sfl::write_memory(back);
    EXPECT_TRUE(again == bytes);
    EXPECT_TRUE(sfl::read_memory(again) == back);
    EXPECT_EQ(sfl::dump(back), sfl::dump_bytes(bytes));
  }
}

TEST(RoundTrip, WrittenFilesFollowTheOriginalLayoutRules) {
  for (unsigned seed = 200; seed < 230; ++seed) {
    auto bytes = sfl::write_memory(random_scene(seed));
    // Every directory starts at a multiple of 4 and the file ends with the four
    // closing UPLINK directories (or fewer when there are no sets).
    ASSERT_GE(bytes.size(), 20u + 12u);
    EXPECT_EQ(bytes.size() % 4, 0u);
    EXPECT_EQ(std::vector<std::uint8_t>(bytes.end() - 12, bytes.end()),
              (std::vector<std::uint8_t>{0, 0, 0, 11, 0, 0, 0, 1, 0, 0, 0, 0}));
  }
}

TEST(RoundTrip, EmptyScenesSetsAndResolutions) {
  sfl::Scene empty;
  auto b0 = sfl::write_memory(empty);
  EXPECT_TRUE(sfl::read_memory(b0) == sfl::read_memory(sfl::write_memory(sfl::read_memory(b0))));
  EXPECT_EQ(sfl::read_memory(b0).sets.size(), 0u);
  sfl::Scene s;
  s.sets.emplace_back(sfl::PropertySet({Property::Position}), 0);  // one empty resolution
  s.sets.emplace_back(sfl::PropertySet({Property::Position, Property::Radius}), 0);
  s.sets.back().mutable_resolutions().clear();  // a set without resolutions
  sfl::Scene back = sfl::read_memory(sfl::write_memory(s));
  ASSERT_EQ(back.sets.size(), 2u);
  EXPECT_EQ(back.sets[0].resolutions().size(), 1u);
  EXPECT_EQ(back.sets[0].resolutions()[0].size(), 0u);
  EXPECT_EQ(back.sets[1].resolutions().size(), 0u);
  EXPECT_TRUE(sfl::write_memory(back) == sfl::write_memory(s));
}

TEST(RoundTrip, UnknownEntriesSurviveByteForByte) {
  sfl::Scene s = sfl::make_scene(sfl::PropertySet({Property::Position}), 2);
  sfl::UnknownEntry big{0x0400, 6, 3, true, {0x3F, 0x80, 0, 0, 0x40, 0, 0, 0, 0x40, 0x40, 0, 0}};
  sfl::UnknownEntry small{0x0401, 0, 2, false, {7, 9, 0, 0}};
  s.header.entries.unknown = {big, small};
  s.header.entries.tags = {0x0400, 0x0401};
  s.sets[0].entries.unknown = {small};
  s.sets[0].entries.tags = {0x0401};
  s.sets[0].mutable_resolution(0).entries.unknown = {big};
  s.sets[0].mutable_resolution(0).entries.tags = {0x0400};
  auto bytes = sfl::write_memory(s);
  sfl::Scene back = sfl::read_memory(bytes);
  EXPECT_EQ(back.header.entries.unknown, s.header.entries.unknown);
  EXPECT_EQ(back.sets[0].entries.unknown, s.sets[0].entries.unknown);
  EXPECT_EQ(back.sets[0].resolutions()[0].entries.unknown, s.sets[0].resolutions()[0].entries.unknown);
  EXPECT_TRUE(sfl::write_memory(back) == bytes);
}

TEST(RoundTrip, PaddingAndUnknownPropertyBytesSurvive) {
  // Record: unknown property bit 15 at offset 0 (4 bytes), position at 4, 2 padding bytes.
  sfl::PropertySet props({Property::Position});
  props.set_bit(15, true);
  sfl::Scene s = sfl::make_scene(props, 3);
  s.sets[0].set_stored_layout(sfl::RecordLayout{18, {{0, 4}, {15, 0}}, true});
  for (std::size_t i = 0; i < 3; ++i) s.sets[0].mutable_resolution(0).mutable_positions()[i] = {1.0f * i, 2, 3};
  auto bytes = sfl::write_memory(s);
  // Scribble into the unknown field and the padding of every record.
  sfl::StreamReader probe(bytes, "probe");
  ASSERT_EQ(probe.num_surfels(0, 0), 3u);
  // Find the first record by its position bytes (0, 2, 3 at offset 4).
  std::size_t rec0 = 0;
  for (std::size_t off = 20; off + 54 <= bytes.size(); ++off)
    if (std::equal(bytes.begin() + static_cast<std::ptrdiff_t>(off + 4),
                   bytes.begin() + static_cast<std::ptrdiff_t>(off + 16),
                   std::begin({std::uint8_t{0}, std::uint8_t{0}, std::uint8_t{0}, std::uint8_t{0},
                               std::uint8_t{0x40}, std::uint8_t{0}, std::uint8_t{0}, std::uint8_t{0},
                               std::uint8_t{0x40}, std::uint8_t{0x40}, std::uint8_t{0}, std::uint8_t{0}}))) {
      rec0 = off;
      break;
    }
  ASSERT_NE(rec0, 0u);
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t k : {0u, 1u, 2u, 3u, 16u, 17u}) bytes[rec0 + 18 * i + k] = static_cast<std::uint8_t>(0xA0 + i + k);
  }
  sfl::Scene back = sfl::read_memory(bytes);
  EXPECT_EQ(back.sets[0].resolutions()[0].positions()[2], (sfl::Vec3f{2, 2, 3}));
  EXPECT_TRUE(sfl::write_memory(back) == bytes);
  EXPECT_FALSE(back.sets[0].resolutions()[0].raw_records().empty());
}

}  // namespace
