// map_textures refuses a parameterization with a direction that is not a unit vector (a NaN
// stored angle), naming the surfel, instead of colouring it black.
#include "levelset/texturemap/map.h"

#include "levelset/base/error.h"
#include "support/test_models.h"

#include <gtest/gtest.h>

#include <limits>

namespace {

using namespace levelset;

TEST(MapTextures, NonFiniteDirectionRefusedWithTheSurfel) {
  const surfels::SurfelCloud cloud = mapping_test::fibonacci_sphere(100);
  spheremap::Parameterization param;
  param.directions = cloud.positions;
  param.directions[42].x = std::numeric_limits<double>::quiet_NaN();
  const texturemap::TextureSet textures;
  try {
    (void)texturemap::map_textures(cloud, param, {}, textures);
    FAIL() << "a NaN direction was mapped";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.context().surfel, std::optional<std::size_t>(42)) << e.what();
    EXPECT_NE(std::string(e.what()).find("no valid sphere direction"), std::string::npos) << e.what();
  }
  param.directions[42] = cloud.positions[42];
  EXPECT_NO_THROW((void)texturemap::map_textures(cloud, param, {}, textures));
}

} // namespace
