// Normal compression and record layout rules of the format doc (sections 4.3, 4.4).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sfl/sfl.h"

namespace {

using sfl::NormalCompression;
using sfl::Property;

TEST(NormalCodec, UnitAxesDecodeOffCentreAsDocumented) {
  auto c16 = sfl::decode_normal(NormalCompression::Cubic16,
                                sfl::encode_normal(NormalCompression::Cubic16, 1, 0, 0));
  ASSERT_TRUE(c16);
  EXPECT_NEAR((*c16)[0], 0.999748, 1e-6);
  EXPECT_NEAR((*c16)[1], 0.015869, 1e-6);
  EXPECT_NEAR((*c16)[2], 0.015869, 1e-6);
  auto c32 = sfl::decode_normal(NormalCompression::Cubic32,
                                sfl::encode_normal(NormalCompression::Cubic32, 1, 0, 0));
  ASSERT_TRUE(c32);
  EXPECT_NEAR((*c32)[0], 0.99999999, 1e-8);
  EXPECT_NEAR((*c32)[1], 6.1e-5, 1e-6);
}

TEST(NormalCodec, FaceCodesAndZeroCode) {
  // Face field: z>0 -> 0, z<=0 -> 1, y>0 -> 2, y<=0 -> 3, x>0 -> 4, x<=0 -> 5.
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic32, 0, 0, 1) >> 29, 0u);
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic32, 0, 0, -1) >> 29, 1u);
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic32, 0, 1, 0) >> 29, 2u);
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic32, 0, -1, 0) >> 29, 3u);
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic32, 1, 0, 0) >> 29, 4u);
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic16, -1, 0, 0) >> 13, 5u);
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic16, 0, 0, 0), 0xC000u);
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic32, 0, 0, 0), 0xC0000000u);
  auto zero = sfl::decode_normal(NormalCompression::Cubic32, 0xC0000000u);
  ASSERT_TRUE(zero);
  EXPECT_EQ((*zero)[0], 0.0);
  EXPECT_FALSE(sfl::decode_normal(NormalCompression::Cubic32, 0xE0000000u));  // face 7
  // Ties go to x, then y.
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic32, 1, 1, 1) >> 29, 4u);
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic32, 0, 1, 1) >> 29, 2u);
  // Not-a-number input gives the zero code instead of undefined behaviour.
  EXPECT_EQ(sfl::encode_normal(NormalCompression::Cubic16, NAN, 0, 1), 0xC000u);
}

TEST(NormalCodec, RandomDirectionsRoundTripWithinQuantisation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 2000; ++i) {
    double x = g(rng), y = g(rng), z = g(rng);
    double l = std::sqrt(x * x + y * y + z * z);
    x /= l, y /= l, z /= l;
    for (auto c : {NormalCompression::Cubic16, NormalCompression::Cubic32}) {
      std::uint32_t code = sfl::encode_normal(c, x, y, z);
      auto v = sfl::decode_normal(c, code);
      ASSERT_TRUE(v);
      double err = std::acos(std::min(1.0, (*v)[0] * x + (*v)[1] * y + (*v)[2] * z));
      EXPECT_LT(err, c == NormalCompression::Cubic16 ? 0.05 : 2e-4);
      // Decoding then re-encoding reproduces the code (stable quantisation cells),
      // except in the outermost cells (q = 0 or 2^B - 1), whose centres lie exactly on a cube edge
      // where the tie rule may pick the neighbouring face.
      const int b = c == NormalCompression::Cubic16 ? 6 : 14;
      const std::uint32_t qmax = (1u << b) - 1;
      auto inner = [&](std::uint32_t q) { return q != 0 && q != qmax; };
      if (inner(code & qmax) && inner((code >> b) & qmax)) {
        EXPECT_EQ(sfl::encode_normal(c, (*v)[0], (*v)[1], (*v)[2]), code);
      }
    }
  }
}

TEST(Layout, DocumentedExamples) {
  using sfl::ColorModel;
  auto offset = [](const sfl::RecordLayout& l, Property p) {
    for (auto& f : l.fields)
      if (f.bit == static_cast<unsigned>(p)) return static_cast<int>(f.offset);
    return -1;
  };
  auto a = sfl::compute_layout(sfl::PropertySet({Property::Position}));
  EXPECT_EQ(a.surfel_size, 12u);
  auto b = sfl::compute_layout(sfl::PropertySet(
      {Property::Position, Property::Normal, Property::Radius, Property::DiffuseColor},
      NormalCompression::None, ColorModel::Rgb));
  EXPECT_EQ(b.surfel_size, 31u);
  EXPECT_EQ(offset(b, Property::Radius), 24);
  EXPECT_EQ(offset(b, Property::DiffuseColor), 28);
  sfl::PropertySet ps3d({Property::Position, Property::Normal, Property::Radius,
                         Property::DiffuseColor, Property::SpecularColor, Property::Flags},
                        NormalCompression::Cubic32, ColorModel::Rgba);
  EXPECT_EQ(ps3d.words()[0], 0x080F141Fu);
  auto c = sfl::compute_layout(ps3d);
  EXPECT_EQ(c.surfel_size, 32u);
  EXPECT_EQ(offset(c, Property::Normal), 12);
  EXPECT_EQ(offset(c, Property::Radius), 16);
  EXPECT_EQ(offset(c, Property::Flags), 20);
  EXPECT_EQ(offset(c, Property::DiffuseColor), 24);
  EXPECT_EQ(offset(c, Property::SpecularColor), 28);
  auto d = sfl::compute_layout(sfl::PropertySet(
      {Property::Position, Property::Normal, Property::Radius, Property::DiffuseColor},
      NormalCompression::Cubic16, ColorModel::Rgb));
  EXPECT_EQ(d.surfel_size, 21u);
  EXPECT_EQ(offset(d, Property::Radius), 12);
  EXPECT_EQ(offset(d, Property::Normal), 16);
  EXPECT_EQ(offset(d, Property::DiffuseColor), 18);
  auto e = sfl::compute_layout(sfl::PropertySet({Property::Position, Property::NormalInfoThetaPhi}));
  EXPECT_EQ(e.surfel_size, 20u);
  EXPECT_EQ(offset(e, Property::NormalInfoThetaPhi), 0);
  EXPECT_EQ(offset(e, Property::Position), 8);
}

TEST(Layout, RaysGetTheirOwnBytesUnlessTheOriginalDefectIsAsked) {
  sfl::PropertySet p({Property::Position, Property::NormalInfoRayOne, Property::NormalInfoRayTwo});
  auto fixed = sfl::compute_layout(p);
  EXPECT_EQ(fixed.surfel_size, 36u);
  auto original = sfl::compute_layout(p, true);
  EXPECT_EQ(original.surfel_size, 12u);
  for (auto& f : original.fields) EXPECT_EQ(f.offset, 0u);
}

TEST(Properties, ColourModelsAndSizes) {
  using sfl::ColorModel;
  for (auto [m, n] : {std::pair{ColorModel::L, 1}, {ColorModel::LA, 2}, {ColorModel::Rgb, 3},
                      {ColorModel::Rgba, 4}, {ColorModel::Yuv, 3}, {ColorModel::Yuva, 4}}) {
    sfl::PropertySet p({Property::DiffuseColor});
    p.set_color_model(m);
    EXPECT_EQ(p.color_model(), m);
    EXPECT_EQ(p.field_size(Property::DiffuseColor), static_cast<std::size_t>(n));
  }
  sfl::PropertySet none({Property::DiffuseColor});
  EXPECT_FALSE(none.stores(Property::DiffuseColor));  // colour bit without a model: no data
  sfl::PropertySet odd(std::vector<std::uint32_t>{0x00030400u});
  EXPECT_EQ(odd.color_model(), ColorModel::Unsupported);
  EXPECT_EQ(odd.field_size(Property::DiffuseColor), 0u);
  EXPECT_EQ(sfl::property_from_name("diffuse_color"), Property::DiffuseColor);
  EXPECT_EQ(sfl::property_from_name("TEXTURE_UV"), Property::TextureUv);
  EXPECT_FALSE(sfl::property_from_name("colour"));
  for (Property p : sfl::kAllProperties) EXPECT_EQ(sfl::property_from_name(sfl::property_key(p)), p);
}

}  // namespace
