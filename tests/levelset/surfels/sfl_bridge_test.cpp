// The SFL bridge: clouds out of scenes in world coordinates, directions, mappings and moved
// surfels stored back, every other value kept.
#include "levelset/surfels/sfl_bridge.h"

#include "levelset/base/error.h"
#include "levelset/base/spherical.h"
#include "levelset/surfels/xyzn.h"
#include "support/test_models.h"

#include <sfl/io.h>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>

using namespace levelset;
using namespace levelset::surfels;

TEST(SflBridge, ReadsTheSharedSflModel) {
  const sfl::Scene scene = sfl::read_file(std::string(SURFELTEX_TEST_DATA_DIR) + "/models-sfl/sphere.sfl");
  const SurfelCloud m = cloud_from_scene(scene);
  const SurfelCloud x = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  ASSERT_EQ(m.size(), x.size());
  EXPECT_EQ(surfel_count(scene), m.size());
  for (std::size_t i = 0; i < m.size(); i += 37) {
    EXPECT_LT(glm::length(m.positions[i] - x.positions[i]), 1e-4);
    EXPECT_LT(glm::length(m.normals[i] - x.normals[i]), 1e-3);
    EXPECT_NEAR(m.radii[i], x.radii[i], 1e-6);
  }
}

// A set scaled by 2 and rotated 90 degrees about Z, moved by +5 x: positions through the
// transform, normals through its normal matrix (unit again), radii twice as large.
TEST(SflBridge, SetTransformIsApplied) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(10);
  sfl::Scene scene = scene_from_cloud(m);
  scene.sets[0].transform = sfl::Mat4f{0, -2, 0, 5, 2, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1};
  const SurfelCloud w = cloud_from_scene(scene);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Vec3 want(-2 * m.positions[i].y + 5, 2 * m.positions[i].x, 2 * m.positions[i].z);
    EXPECT_LT(glm::length(w.positions[i] - want), 1e-5);
    EXPECT_LT(glm::length(w.normals[i] - Vec3(-m.normals[i].y, m.normals[i].x, m.normals[i].z)), 1e-5);
    EXPECT_NEAR(w.radii[i], 2.0 * m.radii[i], 1e-6);
  }
  // store_surfels takes world values back into the set's object coordinates.
  store_surfels(scene, w.positions, w.normals);
  const sfl::Resolution& r = scene.sets[0].default_resolution();
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_LT(glm::length(Vec3(r.positions()[i].x, r.positions()[i].y, r.positions()[i].z) - m.positions[i]), 1e-5);
    EXPECT_LT(glm::length(Vec3(r.normals()[i].x, r.normals()[i].y, r.normals()[i].z) - m.normals[i]), 1e-5);
  }
  EXPECT_THROW(store_surfels(scene, std::vector<Vec3>(3), std::vector<Vec3>(3)), levelset::Error);
}

TEST(SflBridge, MissingRadiiAreEstimatedAndMissingNormalsRejected) {
  SurfelCloud m = mapping_test::fibonacci_sphere(300);
  m.radii.clear();
  const SurfelCloud back = cloud_from_scene(scene_from_cloud(m));
  const std::vector<double> estimated = estimate_radii(m.positions);
  for (std::size_t i = 0; i < m.size(); ++i) EXPECT_NEAR(back.radii[i], estimated[i], 1e-5);
  sfl::Scene no_normals = sfl::make_scene(sfl::PropertySet({sfl::Property::Position}), 4);
  try {
    (void)cloud_from_scene(no_normals);
    FAIL() << "a set without normals was accepted";
  } catch (const levelset::Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.context().surfel, 0u);
  }
}

// Directions are stored as float angles in the world frame and read back as exactly what
// round_to_stored gives: two directions 1e-9 rad apart (a crowded limb) become one.
TEST(SflBridge, DirectionsAreStoredAsRoundToStoredGivesThem) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(200, 2.0, {1, 1, 1});
  sfl::Scene scene = scene_from_cloud(m);
  EXPECT_FALSE(has_directions(scene));
  EXPECT_THROW((void)stored_directions(scene), levelset::Error);
  std::vector<Vec3> d;
  for (const Vec3& p : m.positions) d.push_back(glm::normalize(p - Vec3(1, 1, 1)));
  d[1] = glm::normalize(d[0] + Vec3(1e-9, 0.0, 0.0));
  ASSERT_NE(d[1], d[0]);
  store_directions(scene, d);
  const sfl::Scene back = sfl::read_memory(sfl::write_memory(scene));
  ASSERT_TRUE(has_directions(back));
  const std::vector<Vec3> read = stored_directions(back);
  const std::vector<Vec3> rounded = round_to_stored(d);
  ASSERT_EQ(read.size(), d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(read[i], rounded[i]) << "surfel " << i;
    EXPECT_LT(glm::length(read[i] - d[i]), 1e-6);
  }
  EXPECT_EQ(rounded[1], rounded[0]);
  EXPECT_EQ(round_to_stored(rounded), rounded); // idempotent
  // The angles are the world frame's: theta from +Z, phi from +X towards +Y.
  const auto tp = back.sets[0].default_resolution().column<sfl::Vec2f>(sfl::Property::NormalInfoThetaPhi);
  const Vec2 want = spherical_angles(d[5], {0, 0, 1}, {1, 0, 0});
  EXPECT_EQ(tp[5].x, float(want.x));
  EXPECT_EQ(tp[5].y, float(want.y));
  EXPECT_THROW(store_directions(scene, std::vector<Vec3>(3)), levelset::Error);
}

TEST(SflBridge, MappingIsStoredAndOtherValuesKept) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(50);
  sfl::Scene scene = scene_from_cloud(m);
  scene.sets[0].add_property(sfl::Property::Flags);
  scene.sets[0].mutable_default_resolution().mutable_flags()[3] = 0x5u; // user bits survive
  const sfl::Scene before = scene;
  std::vector<std::uint8_t> texture(50, 0);
  texture[3] = 6;
  store_texture_mapping(scene, texture, std::vector<Vec2>(50, Vec2(0.25, 0.75)),
                        std::vector<Vec3>(50, Vec3(1, 0.5, 0)));
  const sfl::Scene back = sfl::read_memory(sfl::write_memory(scene));
  const sfl::Resolution& r = back.sets[0].default_resolution();
  const sfl::Resolution& r0 = before.sets[0].default_resolution();
  EXPECT_EQ(r.flags()[3], 0x5u | (6u << kFlagsTextureShift) | kFlagsMapped);
  EXPECT_EQ((r.flags()[0] & kFlagsTextureMask) >> kFlagsTextureShift, 0u);
  EXPECT_EQ(r.texture_uvs()[7], (sfl::Vec2f{0.25f, 0.75f}));
  EXPECT_EQ(r.diffuse_colors()[7].r, 255);
  EXPECT_EQ(r.diffuse_colors()[7].g, 128);
  EXPECT_EQ(r.diffuse_colors()[7].b, 0);
  EXPECT_EQ(stored_texture_uvs(back).size(), 50u);
  EXPECT_EQ(stored_texture_ids(back), texture);
  // Without the mapped bit the FLAGS bits 28-30 are not a texture ID.
  EXPECT_EQ(stored_texture_ids(before), std::vector<std::uint8_t>(50, 0));
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(r.positions()[i], r0.positions()[i]);
    EXPECT_EQ(r.normals()[i], r0.normals()[i]);
    EXPECT_EQ(r.radii()[i], r0.radii()[i]);
  }
  EXPECT_THROW(store_texture_mapping(scene, std::vector<std::uint8_t>(10), std::vector<Vec2>(10),
                                     std::vector<Vec3>(10)),
               levelset::Error);
  texture[0] = 8;
  EXPECT_THROW(store_texture_mapping(scene, texture, std::vector<Vec2>(50), std::vector<Vec3>(50)), levelset::Error);
}
