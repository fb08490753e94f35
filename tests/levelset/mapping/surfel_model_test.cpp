// SFL bridge: surfels out of scenes, parameterization and mapping stored and reloaded.
#include "levelset/mapping/surfel_model.h"
#include "test_models.h"

#include <unistd.h>
#include <sfl/io.h>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <filesystem>

using namespace levelset;
using namespace levelset::mapping;

TEST(SurfelModel, ReadsTheSharedSflModel) {
  const sfl::Scene scene = sfl::read_file(std::string(SURFELTEX_TEST_DATA_DIR) + "/models-sfl/sphere.sfl");
  const SurfelModel m = surfels_from_scene(scene);
  const SurfelModel x = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  ASSERT_EQ(m.size(), x.size());
  for (std::size_t i = 0; i < m.size(); i += 37) {
    EXPECT_LT(glm::length(m.positions[i] - x.positions[i]), 1e-4);
    EXPECT_LT(glm::length(m.normals[i] - x.normals[i]), 1e-3);
  }
}

TEST(SurfelModel, SetTransformIsApplied) {
  SurfelModel m = mapping_test::fibonacci_sphere(10);
  sfl::Scene scene = scene_from_surfels(m);
  scene.sets[0].transform = sfl::Mat4f{0, -1, 0, 5, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; // 90 deg about Z, +5 x
  const SurfelModel w = surfels_from_scene(scene);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Vec3 want(-m.positions[i].y + 5, m.positions[i].x, m.positions[i].z);
    EXPECT_LT(glm::length(w.positions[i] - want), 1e-5);
    EXPECT_LT(glm::length(w.normals[i] - Vec3(-m.normals[i].y, m.normals[i].x, m.normals[i].z)), 1e-5);
  }
}

TEST(SurfelModel, ParameterizationRoundTripsThroughSfl) {
  const SurfelModel m = mapping_test::fibonacci_sphere(700, 2.0, {1, 1, 1});
  sfl::Scene scene = scene_from_surfels(m);
  EXPECT_FALSE(has_parameterization(scene));
  const Parameterization p = parameterize({m.positions, m.normals});
  store_parameterization(scene, p);
  const sfl::Scene back = sfl::read_memory(sfl::write_memory(scene));
  ASSERT_TRUE(has_parameterization(back));
  const Parameterization q = load_parameterization(back, surfels_from_scene(back));
  ASSERT_EQ(q.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_LT(glm::length(q.directions[i] - p.directions[i]), 1e-6);
  // A different frame at map time changes the angles, not the directions.
  ParameterizationOptions o;
  o.pole = {1, 0, 0};
  o.zero = {0, 1, 0};
  const Parameterization r = load_parameterization(back, surfels_from_scene(back), o);
  EXPECT_NEAR(r.angles(0).x, std::acos(glm::dot(r.directions[0], Vec3(1, 0, 0))), 1e-9);
  EXPECT_THROW((void)load_parameterization(scene_from_surfels(m), m), std::invalid_argument);
}

// The run that computes a parameterization sees the one it stores: rounded to float angles,
// exactly what a later run reads back, and two directions 1e-9 rad apart (a crowded limb)
// become one.
TEST(SurfelModel, RoundToStoredIsWhatTheFileGivesBack) {
  const SurfelModel m = mapping_test::fibonacci_sphere(200);
  sfl::Scene scene = scene_from_surfels(m);
  Parameterization p = parameterize({m.positions, m.normals});
  p.directions[1] = glm::normalize(p.directions[0] + Vec3(1e-9, 0.0, 0.0));
  ASSERT_NE(p.directions[1], p.directions[0]);
  store_parameterization(scene, p);
  round_to_stored(p);
  const Parameterization back = load_parameterization(sfl::read_memory(sfl::write_memory(scene)), m);
  ASSERT_EQ(back.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(back.directions[i], p.directions[i]) << "surfel " << i;
  EXPECT_EQ(p.directions[1], p.directions[0]);
  round_to_stored(p); // idempotent
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(back.directions[i], p.directions[i]) << "surfel " << i;
}

TEST(SurfelModel, MappingIsStoredAndOtherValuesKept) {
  SurfelModel m = mapping_test::fibonacci_sphere(50);
  sfl::Scene scene = scene_from_surfels(m);
  scene.sets[0].add_property(sfl::Property::Flags);
  scene.sets[0].mutable_default_resolution().mutable_flags()[3] = 0x5u; // user bits survive
  const sfl::Scene before = scene;
  SurfelMapping mapping;
  mapping.texture.assign(50, 0);
  mapping.texture[3] = 6;
  mapping.uv.assign(50, Vec2(0.25, 0.75));
  mapping.anchored.assign(50, 0);
  store_mapping(scene, mapping, std::vector<glm::dvec3>(50, glm::dvec3(1, 0.5, 0)));
  const sfl::Scene back = sfl::read_memory(sfl::write_memory(scene));
  const sfl::Resolution& r = back.sets[0].default_resolution();
  const sfl::Resolution& r0 = before.sets[0].default_resolution();
  EXPECT_EQ(r.flags()[3], 0x5u | (6u << kFlagsTextureShift) | kFlagsMapped);
  EXPECT_EQ((r.flags()[0] & kFlagsTextureMask) >> kFlagsTextureShift, 0u);
  EXPECT_EQ(r.texture_uvs()[7], (sfl::Vec2f{0.25f, 0.75f}));
  EXPECT_EQ(r.diffuse_colors()[7].r, 255);
  EXPECT_EQ(r.diffuse_colors()[7].g, 128);
  EXPECT_EQ(r.diffuse_colors()[7].b, 0);
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(r.positions()[i], r0.positions()[i]);
    EXPECT_EQ(r.normals()[i], r0.normals()[i]);
    EXPECT_EQ(r.radii()[i], r0.radii()[i]);
  }
  mapping.uv.resize(10);
  EXPECT_THROW(store_mapping(scene, mapping, std::vector<glm::dvec3>(10)), std::invalid_argument);
}

TEST(SurfelModel, ReadXyznValidates) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto bad = (dir / ("surfeltex_bad_" + std::to_string(::getpid()) + ".xyzn")).string();
  std::FILE* f = std::fopen(bad.c_str(), "w");
  std::fputs("0 0 0 0 0 1 0.1\n1 2 3\n", f);
  std::fclose(f);
  try {
    (void)read_xyzn(bad);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  const SurfelModel spot = read_xyzn(mapping_test::test_model("spot.xyzn"));
  EXPECT_EQ(spot.colours.size(), spot.size()); // the 10-column model has colours
}
