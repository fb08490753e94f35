// Headless splat renderer: coverage, colours, z-buffer order, views, image output.
#include "levelset/texturemap/render.h"
#include "levelset/base/error.h"
#include "support/test_models.h"

#include <unistd.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>

using namespace levelset;
using namespace levelset::texturemap;
using levelset::surfels::SurfelCloud;

TEST(Render, SphereCoversTheCentreNotTheCorners) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(4000);
  std::vector<glm::dvec3> colours(s.size(), glm::dvec3(1, 0, 0));
  RenderOptions o;
  o.width = 64;
  o.height = 48;
  o.ambient = 1.0; // unshaded: the colour itself
  const RgbImage img = render_surfels({&s.positions, &s.normals, &s.radii, &colours}, o);
  EXPECT_EQ(img.width, 64);
  EXPECT_EQ(img.height, 48);
  const glm::dvec3 centre = img.at(32, 24);
  EXPECT_NEAR(centre.x, 1.0, 1e-6);
  EXPECT_NEAR(centre.y, 0.0, 1e-6);
  EXPECT_EQ(img.at(0, 0), glm::dvec3(1, 1, 1)); // background
  // The fit puts the sphere plus its splat radius into 90 % of the height; a disc covers
  // pi/4 of its bounding square and the aspect keeps it round.
  const double diameter = 0.9 * 48 / (1.0 + s.radii[0]);
  const double fraction = double(img.covered()) / (64.0 * 48.0);
  EXPECT_NEAR(fraction, 3.14159 / 4 * diameter * diameter / (64.0 * 48.0), 0.04);
}

TEST(Render, NearerSurfelWins) {
  // Two big discs facing +Z; the one at z = 1 hides the one at z = 0 in the front view,
  // the other way round in the back view.
  const std::vector<Vec3> pos = {{0, 0, 0}, {0, 0, 1}};
  const std::vector<Vec3> nrm = {{0, 0, 1}, {0, 0, 1}};
  const std::vector<double> radii = {1.0, 1.0};
  const std::vector<glm::dvec3> col = {{0, 0, 1}, {0, 1, 0}};
  RenderOptions o;
  o.width = o.height = 32;
  o.ambient = 1.0;
  const RgbImage front = render_surfels({&pos, &nrm, &radii, &col}, o);
  EXPECT_EQ(front.at(16, 16), glm::dvec3(0, 1, 0));
  o.view = parse_view("back"); // facing away: culled beyond -0.2 -> background... both culled
  const RgbImage back = render_surfels({&pos, &nrm, &radii, &col}, o);
  EXPECT_EQ(back.covered(), 0u);
  const std::vector<Vec3> nrm_back = {{0, 0, -1}, {0, 0, -1}};
  const RgbImage back2 = render_surfels({&pos, &nrm_back, &radii, &col}, o);
  EXPECT_EQ(back2.at(16, 16), glm::dvec3(0, 0, 1));
}

TEST(Render, TopViewSeesTheTopOfAnOffsetModel) {
  // Surfel A faces +Y at y = 1, surfel B faces +Z at y = -1: only A is visible from the top.
  const std::vector<Vec3> pos = {{0, 1, 0}, {0, -1, 0}};
  const std::vector<Vec3> nrm = {{0, 1, 0}, {0, 0, 1}};
  const std::vector<double> radii = {0.5, 0.5};
  const std::vector<glm::dvec3> col = {{1, 0, 0}, {0, 0, 1}};
  RenderOptions o;
  o.width = o.height = 40;
  o.ambient = 1.0;
  o.view = parse_view("top");
  const RgbImage img = render_surfels({&pos, &nrm, &radii, &col}, o);
  bool red = false;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) red = red || img.at(x, y) == glm::dvec3(1, 0, 0);
  EXPECT_TRUE(red);
}

TEST(Render, WritesAReadablePng) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(500);
  RenderOptions o;
  o.width = 50;
  o.height = 30;
  const RgbImage img = render_surfels({&s.positions, &s.normals, &s.radii, nullptr}, o);
  const std::string path = (std::filesystem::temp_directory_path() / ("surfeltex_render_test_" + std::to_string(::getpid()) + ".png")).string();
  write_image(img, path);
  auto in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in != nullptr);
  EXPECT_EQ(in->spec().width, 50);
  EXPECT_EQ(in->spec().height, 30);
  in->close();
  std::filesystem::remove(path);
  EXPECT_THROW(write_image(img, "/nonexistent/dir/x.png"), levelset::Error);
  EXPECT_THROW((void)render_surfels({&s.positions, nullptr, nullptr, nullptr}, o), levelset::Error);
}
