// Texture images through OIIO: formats, sRGB/linear handling, wrap modes, filtering, errors.
#include "levelset/texturemap/textures.h"
#include "levelset/base/error.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

using namespace levelset::texturemap;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("surfeltex_textures_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

/// Writes a w x h image whose pixel (x, y) has the colour f(x, y) (floats in [0, 1]).
template <class F>
std::string write_test_image(const std::string& name, int w, int h, int channels, OIIO::TypeDesc type, F f) {
  const std::string path = (temp_dir() / name).string();
  std::vector<float> px(std::size_t(w * h * channels));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec3 c = f(x, y);
      for (int k = 0; k < channels; ++k) px[std::size_t((y * w + x) * channels + k)] = float(c[k % 3]);
    }
  auto out = OIIO::ImageOutput::create(path);
  EXPECT_TRUE(out != nullptr) << path;
  OIIO::ImageSpec spec(w, h, channels, type);
  EXPECT_TRUE(out->open(path, spec)) << out->geterror();
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
  return path;
}

glm::dvec3 quadrants(int x, int y) { // 4 x 4: red, green / blue, white quadrants
  if (y < 2) return x < 2 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return x < 2 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 1, 1);
}

void expect_colour(const glm::dvec3& got, const glm::dvec3& want, double tol = 1e-2) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

} // namespace

class TextureFormats : public ::testing::TestWithParam<std::pair<const char*, OIIO::TypeDesc::BASETYPE>> {};

TEST_P(TextureFormats, PixelCentresAndOrientation) {
  const auto [ext, base] = GetParam();
  const std::string path = write_test_image(std::string("quad") + ext, 4, 4, 3, OIIO::TypeDesc(base), quadrants);
  TextureSet t(TextureOptions{TextureWrap::Clamp, TextureFilter::Bilinear});
  t.load(0, path);
  EXPECT_EQ(t.size(0), glm::ivec2(4, 4));
  // u to the right, v down: (0.125, 0.125) is the top-left pixel centre.
  expect_colour(t.sample(0, {0.125, 0.125}), {1, 0, 0}, 0.03);
  expect_colour(t.sample(0, {0.875, 0.125}), {0, 1, 0}, 0.03);
  expect_colour(t.sample(0, {0.125, 0.875}), {0, 0, 1}, 0.03);
  expect_colour(t.sample(0, {0.875, 0.875}), {1, 1, 1}, 0.03);
}

INSTANTIATE_TEST_SUITE_P(Formats, TextureFormats,
                         ::testing::Values(std::make_pair(".png", OIIO::TypeDesc::UINT8),
                                           std::make_pair(".tif", OIIO::TypeDesc::UINT16),
                                           std::make_pair(".bmp", OIIO::TypeDesc::UINT8),
                                           std::make_pair(".exr", OIIO::TypeDesc::HALF),
                                           std::make_pair(".jpg", OIIO::TypeDesc::UINT8)));

TEST(Textures, LinearFloatImagesAreConvertedToSrgb) {
  const std::string path = write_test_image("grey.exr", 4, 4, 3, OIIO::TypeDesc::FLOAT,
                                            [](int, int) { return glm::dvec3(0.214); }); // linear 0.214 = sRGB 0.5
  TextureSet t;
  t.load(3, path);
  const glm::dvec3 c = t.sample(3, {0.5, 0.5});
  EXPECT_NEAR(c.x, 0.5, 0.01);
  const std::string png = write_test_image("grey.png", 4, 4, 3, OIIO::TypeDesc::UINT8,
                                           [](int, int) { return glm::dvec3(0.5); }); // stored sRGB: kept
  t.load(4, png);
  EXPECT_NEAR(t.sample(4, {0.5, 0.5}).x, 0.5, 0.01);
}

TEST(Textures, GreyImagesExpandToRgb) {
  const std::string path =
      write_test_image("g.png", 2, 2, 1, OIIO::TypeDesc::UINT8, [](int x, int) { return glm::dvec3(x ? 1.0 : 0.0); });
  TextureSet t(TextureOptions{TextureWrap::Clamp, TextureFilter::Bilinear});
  t.load(1, path);
  expect_colour(t.sample(1, {0.25, 0.5}), {0, 0, 0});
  expect_colour(t.sample(1, {0.75, 0.5}), {1, 1, 1});
}

TEST(Textures, RepeatWrapsAndClampHolds) {
  const std::string path = write_test_image("wrap.png", 4, 4, 3, OIIO::TypeDesc::UINT8, quadrants);
  TextureSet repeat(TextureOptions{TextureWrap::Repeat, TextureFilter::Bilinear});
  repeat.load(0, path);
  expect_colour(repeat.sample(0, {1.125, 0.125}), {1, 0, 0}, 0.03); // one period on: red again
  expect_colour(repeat.sample(0, {-0.125, 0.125}), {0, 1, 0}, 0.03); // wraps to the right edge
  TextureSet clamp(TextureOptions{TextureWrap::Clamp, TextureFilter::Bilinear});
  clamp.load(0, path);
  expect_colour(clamp.sample(0, {1.6, 0.125}), {0, 1, 0}, 0.03);
  expect_colour(clamp.sample(0, {-0.6, 0.125}), {1, 0, 0}, 0.03);
}

TEST(Textures, FootprintFiltersAwayAliasing) {
  // 256 x 256 one-pixel checkerboard: a point lookup sees black or white, a lookup with a
  // footprint of many texels averages to mid grey (sRGB values averaged: 0.5).
  const std::string path = write_test_image("checker.png", 256, 256, 3, OIIO::TypeDesc::UINT8,
                                            [](int x, int y) { return glm::dvec3((x + y) % 2 ? 1.0 : 0.0); });
  TextureSet t;
  t.load(0, path);
  const double point = t.sample(0, {(10 + 0.5) / 256, (20 + 0.5) / 256}).x;
  EXPECT_TRUE(point < 0.05 || point > 0.95) << point;
  const double wide = t.sample(0, {0.5, 0.5}, {0.1, 0.1}).x;
  EXPECT_NEAR(wide, 0.5, 0.05);
}

TEST(Textures, ClearErrors) {
  TextureSet t;
  EXPECT_THROW(t.load(8, "x.png"), levelset::Error);
  EXPECT_THROW(t.load(-1, "x.png"), levelset::Error);
  try {
    t.load(0, "/nonexistent/brick.png");
    FAIL();
  } catch (const levelset::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/brick.png"), std::string::npos);
  }
  const std::string junk = (temp_dir() / "junk.png").string();
  FILE* f = std::fopen(junk.c_str(), "wb");
  std::fputs("not an image", f);
  std::fclose(f);
  EXPECT_THROW(t.load(0, junk), levelset::Error);
  EXPECT_THROW((void)t.sample(2, {0, 0}), levelset::Error);
  EXPECT_FALSE(t.has(2));
}

TEST(Textures, TruncatedImagesAreRefused) {
  // OIIO's readers fill the missing part of a truncated file (a JPEG with grey) and only
  // report it; load() must refuse such a file, naming it. (A truncated PNG is refused too,
  // but OIIO 2.4's PNG reader leaks its error string when libpng jumps out of the read,
  // which LeakSanitizer reports.)
  for (const char* ext : {".jpg"}) {
    const std::string path = write_test_image(std::string("gradient") + ext, 256, 256, 3, OIIO::TypeDesc::UINT8,
                                              [](int x, int y) { return glm::dvec3(x / 255.0, y / 255.0, 0.5); });
    TextureSet whole;
    EXPECT_NO_THROW(whole.load(0, path));
    fs::resize_file(path, fs::file_size(path) / 2);
    TextureSet t;
    try {
      t.load(0, path);
      ADD_FAILURE() << ext << ": a truncated image was accepted";
    } catch (const levelset::Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_FALSE(t.has(0));
  }
}

TEST(Textures, ParseTextureArgument) {
  EXPECT_EQ(parse_texture_argument("1=eye.png"), std::make_pair(1, std::string("eye.png")));
  EXPECT_EQ(parse_texture_argument("0=dir/a=b.png").second, "dir/a=b.png");
  EXPECT_THROW((void)parse_texture_argument("eye.png"), levelset::Error);
  EXPECT_THROW((void)parse_texture_argument("9=eye.png"), levelset::Error);
  EXPECT_THROW((void)parse_texture_argument("x=eye.png"), levelset::Error);
  EXPECT_THROW((void)parse_texture_argument("1="), levelset::Error);
}

TEST(Textures, SharedEarthImageLoads) {
  TextureSet t;
  t.load(0, std::string(SURFELTEX_DATA_DIR) + "/textures/earth.jpg");
  EXPECT_EQ(t.size(0), glm::ivec2(2048, 1024));
  const glm::dvec3 pole = t.sample(0, {0.5, 0.01}); // Antarctic/Arctic ice is bright
  EXPECT_GT(pole.x + pole.y + pole.z, 1.5);
}

// A PNG stores colour and alpha apart (unassociated): the alpha mode decides what a surfel
// gets of a half-transparent texel and of a fully transparent one.
TEST(Textures, AlphaModes) {
  const std::string path = (temp_dir() / "alpha.png").string();
  // 4 x 1: two texels (1, 0.5, 0) at alpha 0.5, two texels (0, 0, 1) at alpha 0.
  const std::vector<float> px{1, 0.5f, 0, 0.5f, 1, 0.5f, 0, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0};
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out != nullptr);
  OIIO::ImageSpec spec(4, 1, 4, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1); // the values as given, not divided by alpha
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
  auto sample = [&](AlphaMode mode, double u) {
    TextureOptions o{TextureWrap::Clamp, TextureFilter::Bilinear};
    o.alpha = mode;
    o.background = {0.0, 1.0, 0.0};
    TextureSet t(o);
    t.load(0, path);
    return t.sample(0, {u, 0.5});
  };
  expect_colour(sample(AlphaMode::Premultiplied, 0.125), {0.5, 0.25, 0.0}); // the default
  expect_colour(sample(AlphaMode::Premultiplied, 0.875), {0.0, 0.0, 0.0});
  expect_colour(sample(AlphaMode::Ignore, 0.125), {1.0, 0.5, 0.0});
  expect_colour(sample(AlphaMode::Ignore, 0.875), {0.0, 0.0, 1.0});
  expect_colour(sample(AlphaMode::Background, 0.125), {0.5, 0.75, 0.0});
  expect_colour(sample(AlphaMode::Background, 0.875), {0.0, 1.0, 0.0});
  EXPECT_EQ(TextureOptions{}.alpha, AlphaMode::Premultiplied);
  EXPECT_EQ(alpha_mode_from_string("background"), AlphaMode::Background);
  EXPECT_THROW((void)alpha_mode_from_string("multiply"), levelset::Error);
}
