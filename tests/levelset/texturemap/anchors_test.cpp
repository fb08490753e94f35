// Anchor JSON parsing, round trip and resolution to surfels.
#include "levelset/texturemap/anchors.h"
#include "levelset/base/error.h"

#include <unistd.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <iterator>

using namespace levelset;
using namespace levelset::texturemap;

namespace {
void expect_error(const std::string& json, const std::string& fragment) {
  try {
    (void)parse_anchors(json, "a.json");
    FAIL() << "expected an error for " << json;
  } catch (const levelset::Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}
} // namespace

TEST(Anchors, ParsesIndexAndPositionAnchors) {
  const AnchorSet s = parse_anchors(R"({"version": 1, "anchors": [
      {"surfel": 17, "texture": 1, "uv": [0.25, 0.5]},
      {"position": [0.1, 0.2, 0.3], "uv": [0.75, 1]}]})");
  ASSERT_EQ(s.anchors.size(), 2u);
  EXPECT_EQ(s.anchors[0].surfel, 17u);
  EXPECT_EQ(s.anchors[0].texture, 1);
  EXPECT_EQ(s.anchors[0].uv, glm::dvec2(0.25, 0.5));
  EXPECT_FALSE(s.anchors[1].surfel.has_value());
  EXPECT_EQ(*s.anchors[1].position, Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(s.anchors[1].texture, 0); // default
  EXPECT_EQ(parse_anchors(R"([{"surfel": 0, "uv": [0, 0]}])").anchors.size(), 1u); // bare array
}

TEST(Anchors, RoundTripsThroughJson) {
  AnchorSet s;
  s.anchors.push_back({5, std::nullopt, 7, {0.125, 0.875}});
  s.anchors.push_back({std::nullopt, Vec3(-1.5, 2.25, 1e-3), 3, {1.0 / 3.0, 2.0 / 3.0}});
  const AnchorSet back = parse_anchors(anchors_to_json(s));
  ASSERT_EQ(back.anchors.size(), 2u);
  EXPECT_EQ(back.anchors[0].surfel, 5u);
  EXPECT_EQ(back.anchors[0].texture, 7);
  EXPECT_EQ(back.anchors[0].uv, s.anchors[0].uv);
  EXPECT_EQ(*back.anchors[1].position, *s.anchors[1].position);
  EXPECT_EQ(back.anchors[1].uv, s.anchors[1].uv); // exact: JSON keeps 17 digits
  const auto path = std::filesystem::temp_directory_path() / ("surfeltex_anchors_test_" + std::to_string(::getpid()) + ".json");
  write_anchors(s, path.string());
  EXPECT_EQ(read_anchors(path.string()).anchors.size(), 2u);
  std::filesystem::remove(path);
}

TEST(Anchors, MalformedFilesGiveClearErrors) {
  expect_error("{", "invalid JSON");
  expect_error(R"({"anchors": 3})", "must be an array");
  expect_error(R"({"version": 2, "anchors": []})", "version");
  expect_error(R"([{"surfel": 1, "texture": 8, "uv": [0, 0]}])", "texture ID 8 outside 0-7");
  expect_error(R"([{"surfel": 1, "texture": -1, "uv": [0, 0]}])", "outside 0-7");
  expect_error(R"([{"surfel": 1}])", "missing \"uv\"");
  expect_error(R"([{"uv": [0, 0]}])", "exactly one of");
  expect_error(R"([{"surfel": 1, "position": [0, 0, 0], "uv": [0, 0]}])", "exactly one of");
  expect_error(R"([{"surfel": -3, "uv": [0, 0]}])", "non-negative");
  expect_error(R"([{"position": [0, 0], "uv": [0, 0]}])", "[x, y, z]");
  expect_error(R"([{"surfel": 0, "uv": ["a", 0]}])", "expected a number");
  expect_error(R"([{"surfel": 0, "uv": [0, 0]}, {"surfel": 0, "uv": [0]}])", "anchor 1");
  EXPECT_THROW((void)read_anchors("/nonexistent/anchors.json"), levelset::Error);
}

TEST(Anchors, ResolveSnapsPositionsToTheNearestSurfel) {
  const std::vector<Vec3> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  AnchorSet s;
  s.anchors.push_back({std::nullopt, Vec3(0.9, 1.05, 0.01), 2, {0.5, 0.5}});
  s.anchors.push_back({2, std::nullopt, 0, {0, 1}});
  const auto r = resolve_anchors(s, pos);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].surfel, 3u);
  EXPECT_EQ(r[0].texture, 2);
  EXPECT_EQ(r[1].surfel, 2u);
}

TEST(Anchors, ResolveRejectsAnchorsOnNoSurfel) {
  const std::vector<Vec3> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  AnchorSet far;
  far.anchors.push_back({std::nullopt, Vec3(50, 50, 50), 0, {0, 0}});
  EXPECT_THROW((void)resolve_anchors(far, pos), levelset::Error);
  AnchorSet out_of_range;
  out_of_range.anchors.push_back({4, std::nullopt, 0, {0, 0}});
  try {
    (void)resolve_anchors(out_of_range, pos);
    FAIL();
  } catch (const levelset::Error& e) {
    EXPECT_NE(std::string(e.what()).find("surfel 4 out of range"), std::string::npos) << e.what();
  }
  AnchorSet bad_id;
  bad_id.anchors.push_back({0, std::nullopt, 9, {0, 0}});
  EXPECT_THROW((void)resolve_anchors(bad_id, pos), levelset::Error);
}

TEST(Anchors, UvOutsideTheDocumentedRangeRefused) {
  expect_error(R"([{"surfel": 0, "uv": [1e308, 0]}])", "anchor 0: uv (1e+308, 0) outside [-1e+06, 1e+06]");
  expect_error(R"([{"surfel": 0, "uv": [0, 0]}, {"surfel": 1, "uv": [0, -2e6]}])", "anchor 1: uv");
  EXPECT_NO_THROW((void)parse_anchors(R"([{"surfel": 0, "uv": [-1e6, 1e6]}])"));
  AnchorSet set;
  Anchor infinite;
  infinite.surfel = 0;
  infinite.uv = {0.0, std::numeric_limits<double>::infinity()};
  set.anchors.push_back(infinite);
  try {
    (void)resolve_anchors(set, {Vec3(0.0)});
    FAIL() << "an infinite uv resolved";
  } catch (const levelset::Error& e) {
    EXPECT_NE(std::string(e.what()).find("anchor 0: uv is not finite"), std::string::npos) << e.what();
  }
}

namespace {
/// The message check_anchor_layout throws, or "" if it accepts.
std::string layout_error(const std::vector<ResolvedAnchor>& anchors, const std::vector<Vec3>& directions) {
  try {
    check_anchor_layout(anchors, directions);
  } catch (const levelset::Error& e) {
    return e.what();
  }
  return "";
}

Vec3 unit(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}
} // namespace

TEST(Anchors, LayoutRefusesCoincidentAnchorsNamingThem) {
  const std::vector<Vec3> dirs{unit(0.5, 0.0), unit(0.5, 1.0), unit(1.0, 2.0), unit(0.5, 1.0 + 1e-8)};
  EXPECT_EQ(layout_error({{0, 0, {}}, {1, 0, {}}, {2, 0, {}}}, dirs), "");
  EXPECT_EQ(layout_error({{0, 0, {}}, {1, 0, {}}, {2, 0, {}}, {1, 0, {}}}, dirs),
            "texture 0: anchor 1 and anchor 3 are on one surfel (1)");
  EXPECT_EQ(layout_error({{0, 2, {}}, {1, 2, {}}, {2, 2, {}}, {3, 2, {}}}, dirs),
            "texture 2: anchor 1 and anchor 3 sit at one place on the sphere");
  // One surfel in two textures is fine.
  EXPECT_EQ(layout_error({{0, 0, {}}, {1, 0, {}}, {2, 0, {}}, {0, 1, {}}, {1, 1, {}}, {2, 1, {}}}, dirs), "");
}

TEST(Anchors, LayoutRefusesAnchorsOnOneGreatCircle) {
  std::vector<Vec3> dirs;
  for (int k = 0; k < 6; ++k) dirs.push_back(unit(std::numbers::pi / 2, 0.7 * k)); // the equator
  dirs.push_back(unit(1.2, 0.3));
  std::vector<ResolvedAnchor> equator;
  for (std::size_t k = 0; k < 6; ++k) equator.push_back({k, 1, {}});
  EXPECT_EQ(layout_error(equator, dirs),
            "texture 1: all 6 anchors (anchor 0 to anchor 5) lie on one great circle of the sphere: they span no patch");
  equator.push_back({6, 1, {}}); // one anchor off the circle: a patch
  EXPECT_EQ(layout_error(equator, dirs), "");
  // A tilted great circle too.
  const Vec3 a = glm::normalize(Vec3(1.0, 2.0, 3.0)), b = glm::normalize(glm::cross(a, Vec3(0.0, 0.0, 1.0)));
  std::vector<Vec3> tilted;
  for (int k = 0; k < 4; ++k) tilted.push_back(std::cos(1.3 * k) * a + std::sin(1.3 * k) * b);
  EXPECT_NE(layout_error({{0, 0, {}}, {1, 0, {}}, {2, 0, {}}, {3, 0, {}}}, tilted).find("great circle"),
            std::string::npos);
}

TEST(Anchors, DuplicateCheckScalesToManyAnchors) {
  // 100k anchors on distinct directions and one duplicate pair at the end: found (a quadratic
  // check would take many seconds here; the test only asserts the answer).
  std::vector<Vec3> dirs;
  std::vector<ResolvedAnchor> anchors;
  const std::size_t n = 100000;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n), s = std::sqrt(1.0 - z * z);
    dirs.emplace_back(s * std::cos(golden * double(i)), s * std::sin(golden * double(i)), z);
    anchors.push_back({i, 0, {}});
  }
  EXPECT_EQ(layout_error(anchors, dirs), "");
  dirs.push_back(dirs[12345]);
  anchors.push_back({n, 0, {}});
  EXPECT_EQ(layout_error(anchors, dirs), "texture 0: anchor 12345 and anchor 100000 sit at one place on the sphere");
  EXPECT_EQ(coincident_anchor_directions(dirs), std::make_pair(std::size_t(12345), n));
}

TEST(AnchorProject, TexturesAndOptionsRoundTripRelativeToTheFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("surfeltex_project_test_" + std::to_string(::getpid()));
  fs::create_directories(dir / "images");
  AnchorSet s;
  s.anchors.push_back({3, std::nullopt, 1, {0.25, 0.75}});
  s.textures[0] = (dir / "images" / "stone.png").string();
  s.textures[5] = "/absolute/elsewhere/wood.exr";
  ProjectOptions o;
  o.pipeline.first = spheremap::FirstEvolution::StarShaped;
  o.pipeline.sphere.projection = spheremap::SphereProjection::Harmonic;
  o.pipeline.sphere.pole = Vec3(0.0, 1.0, 0.0);
  o.pipeline.sphere.center = Vec3(0.5, -0.25, 2.0);
  o.pipeline.sphere.zero_surfel = 42;
  o.pipeline.sphere.layout = spheremap::UvLayout::PhiTheta;
  o.pipeline.resolution = 96;
  o.pipeline.max_steps = 123;
  o.pipeline.threads = 2;
  o.pipeline.repair_folds = false;
  o.pipeline.fallbacks = {spheremap::SphereProjection::Tutte, spheremap::SphereProjection::Harmonic};
  o.texture = {TextureWrap::Clamp, TextureFilter::Bilinear};
  s.options = o;
  const fs::path file = dir / "project.json";
  write_anchors(s, file.string());

  // On disk: the image beside the file relative to it, the one elsewhere as it was given.
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"0\": \"images/stone.png\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"projection\": \"harmonic\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"no-hierarchical-fallback\": true"), std::string::npos) << text;
  EXPECT_NE(text.find("\"zero\": \"auto\""), std::string::npos) << text;

  const AnchorSet back = read_anchors(file.string());
  ASSERT_EQ(back.anchors.size(), 1u);
  EXPECT_EQ(back.textures.at(0), (dir / "images" / "stone.png").lexically_normal().generic_string());
  EXPECT_EQ(back.textures.at(5), "/absolute/elsewhere/wood.exr");
  EXPECT_EQ(back.textures.size(), 2u);
  ASSERT_TRUE(back.options.has_value());
  const spheremap::PipelineOptions& p = back.options->pipeline;
  EXPECT_EQ(p.first, spheremap::FirstEvolution::StarShaped);
  EXPECT_EQ(p.sphere.projection, spheremap::SphereProjection::Harmonic);
  EXPECT_EQ(p.sphere.pole, Vec3(0.0, 1.0, 0.0));
  EXPECT_FALSE(p.sphere.zero.has_value()); // automatic: written and read back as "auto"
  EXPECT_EQ(*p.sphere.center, Vec3(0.5, -0.25, 2.0));
  EXPECT_FALSE(p.sphere.pole_surfel.has_value());
  EXPECT_EQ(p.sphere.zero_surfel, 42u);
  EXPECT_EQ(p.sphere.layout, spheremap::UvLayout::PhiTheta);
  EXPECT_EQ(p.resolution, 96);
  EXPECT_EQ(p.max_steps, 123);
  EXPECT_EQ(p.threads, 2);
  EXPECT_FALSE(p.repair_folds);
  EXPECT_EQ(p.fallbacks, o.pipeline.fallbacks);
  EXPECT_EQ(back.options->texture.wrap, TextureWrap::Clamp);
  EXPECT_EQ(back.options->texture.filter, TextureFilter::Bilinear);
  fs::remove_all(dir);
}

TEST(AnchorProject, FilesWithoutTheProjectKeysReadAsBefore) {
  const AnchorSet s = parse_anchors(R"({"version": 1, "anchors": [{"surfel": 2, "uv": [0.5, 0.5]}]})");
  EXPECT_TRUE(s.textures.empty());
  EXPECT_FALSE(s.options.has_value());
  // ... and an anchors-only set writes no project keys.
  const std::string text = anchors_to_json(s);
  EXPECT_EQ(text.find("textures"), std::string::npos);
  EXPECT_EQ(text.find("options"), std::string::npos);
  // Options not given keep the CLI's defaults.
  const AnchorSet partial = parse_anchors(R"({"anchors": [], "options": {"wrap": "clamp"}})");
  ASSERT_TRUE(partial.options.has_value());
  EXPECT_EQ(partial.options->texture.wrap, TextureWrap::Clamp);
  EXPECT_EQ(partial.options->pipeline.sphere.projection, spheremap::PipelineOptions{}.sphere.projection);
  EXPECT_EQ(partial.options->pipeline.fallbacks, spheremap::PipelineOptions{}.fallbacks);
}

TEST(AnchorProject, BadProjectKeysNameTheKey) {
  expect_error(R"({"anchors": [], "textures": {"9": "a.png"}})", "\"textures\".\"9\": texture ID outside 0-7");
  expect_error(R"({"anchors": [], "textures": {"1": 5}})", "\"textures\".\"1\": expected an image path");
  expect_error(R"({"anchors": [], "textures": ["a.png"]})", "\"textures\" must be an object");
  expect_error(R"({"anchors": [], "options": {"projection": "conformal"}})", "\"options\".\"projection\"");
  expect_error(R"({"anchors": [], "options": {"zero": "automatic"}})", "\"options\".\"zero\": expected [x, y, z] or \"auto\"");
  expect_error(R"({"anchors": [], "options": {"pole": [0, 1]}})", "\"options\".\"pole\": expected [x, y, z]");
  expect_error(R"({"anchors": [], "options": {"resolution": 99999}})", "\"options\".\"resolution\": 99999 outside");
  expect_error(R"({"anchors": [], "options": {"no-repair": 1}})", "expected true or false");
  expect_error(R"({"anchors": [], "options": {"polee": [0, 0, 1]}})", "\"options\".\"polee\": unknown option");
}
