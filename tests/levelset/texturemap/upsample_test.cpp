// Upsampling (upsample.h) on the star of tests/data (a polyhedron: its OFF mesh is the exact
// surface) with a generated 1024^2 texture in the default coordinates.
#include "levelset/texturemap/upsample.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "levelset/spheremap/quality.h"
#include "levelset/surfelgraph/fans.h"
#include "levelset/surfelgraph/surface_check.h"
#include "levelset/surfels/mesh.h"
#include "levelset/surfels/neighbor_query.h"
#include "levelset/surfels/xyzn.h"
#include "levelset/texturemap/map.h"
#include "levelset/texturemap/render.h"
#include "support/test_models.h"

#include <sfl/io.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>
#include <unistd.h>

namespace {

using namespace levelset;
namespace fs = std::filesystem;
namespace tx = levelset::texturemap;

/// A 1024^2 texture: cells of 32 texels in four colours, black lines every 128 texels: finer
/// than the star's surfels resolve (stats: texels_before), coarse enough for the dense
/// reference, whose samples are three times closer.
std::string write_fine_texture(const fs::path& dir) {
  tx::RgbImage image;
  image.width = image.height = 1024;
  image.pixels.resize(1024 * 1024 * 3);
  const glm::dvec3 colours[4] = {{0.9, 0.2, 0.2}, {0.2, 0.3, 0.9}, {0.95, 0.9, 0.3}, {0.2, 0.8, 0.4}};
  for (int y = 0; y < 1024; ++y)
    for (int x = 0; x < 1024; ++x) {
      glm::dvec3 c = colours[((x / 32) + 2 * (y / 32)) % 4];
      if (x % 128 < 4 || y % 128 < 4) c = glm::dvec3(0.05);
      for (int k = 0; k < 3; ++k) image.pixels[(std::size_t(y) * 1024 + std::size_t(x)) * 3 + std::size_t(k)] = float(c[k]);
    }
  const std::string path = (dir / "fine_grid.png").string();
  tx::write_image(image, path);
  return path;
}

/// The star with its radial parameterization (pole +Y, phi = 0 towards -Z, as the demo's) and
/// the texture mapped by the default coordinates.
struct MappedStar {
  surfels::SurfelCloud cloud;
  spheremap::Parameterization param;
  tx::MapResult mapping;
};

class Upsample : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("surfeltex_upsample_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    textures_ = new tx::TextureSet();
    const std::string texture = write_fine_texture(*dir_);
    textures_->load(0, texture);
    point_textures_ = new tx::TextureSet({.wrap = tx::TextureWrap::Repeat, .filter = tx::TextureFilter::Bilinear});
    point_textures_->load(0, texture);
    star_ = new MappedStar();
    star_->cloud = surfels::read_xyzn(mapping_test::test_model("star.xyzn"));
    spheremap::TrackedSurface surface{star_->cloud.positions, star_->cloud.normals};
    spheremap::ParameterizationOptions options;
    options.pole = Vec3(0, 1, 0);
    options.zero = Vec3(0, 0, -1);
    star_->param = spheremap::parameterize(surface, options);
    star_->mapping = tx::map_textures(star_->cloud, star_->param, {}, *textures_);
    star_->cloud.colours = star_->mapping.colours;
  }
  static void TearDownTestSuite() {
    delete star_;
    delete textures_;
    delete point_textures_;
    fs::remove_all(*dir_);
    delete dir_;
  }

  static tx::UpsampleResult upsample(const tx::UpsampleOptions& options, Interrupter* interrupter = nullptr) {
    return tx::upsample_surfels(star_->cloud, star_->param, star_->mapping.mapping, *textures_, options, interrupter);
  }

  static fs::path* dir_;
  static tx::TextureSet* textures_;
  static tx::TextureSet* point_textures_; ///< the same image, looked up at a point (the reference's)
  static MappedStar* star_;
};
fs::path* Upsample::dir_ = nullptr;
tx::TextureSet* Upsample::textures_ = nullptr;
tx::TextureSet* Upsample::point_textures_ = nullptr;
MappedStar* Upsample::star_ = nullptr;

surfels::SurfelCloud joined(const surfels::SurfelCloud& a, const surfels::SurfelCloud& b) {
  surfels::SurfelCloud m = a;
  m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
  m.normals.insert(m.normals.end(), b.normals.begin(), b.normals.end());
  m.radii.insert(m.radii.end(), b.radii.begin(), b.radii.end());
  m.colours.insert(m.colours.end(), b.colours.begin(), b.colours.end());
  return m;
}

/// The star's surface sampled densely: the vertices of its mesh and the centroids of the
/// `split`^2 sub-triangles of every triangle (normals: the faces'), coloured by the texture at
/// the exact default coordinates of each sample. split 2: 9 times as dense as the star's surfels.
surfels::SurfelCloud dense_star(const spheremap::Parameterization& param, const tx::TextureSet& textures, int split) {
  const surfels::TriangleMesh mesh = surfels::read_off(mapping_test::test_model("star.off"));
  surfels::SurfelCloud dense;
  std::vector<Vec3> vertex_normals(mesh.vertices.size(), Vec3(0.0));
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const Vec3 area_normal = glm::cross(b - a, c - a);
    for (const std::size_t v : t) vertex_normals[v] += area_normal;
    const Vec3 n = glm::normalize(area_normal);
    const double m = split;
    for (int i = 0; i < split; ++i)
      for (int j = 0; i + j < split; ++j) {
        // the upright sub-triangle (i, j) and, but for the last of a row, the inverted one beside it
        const Vec3 up((i + 1.0 / 3.0) / m, (j + 1.0 / 3.0) / m, 0.0), down((i + 2.0 / 3.0) / m, (j + 2.0 / 3.0) / m, 0.0);
        for (const Vec3& w : {up, down}) {
          if (&w == &down && i + j + 1 >= split) continue;
          dense.positions.push_back(a + w.x * (b - a) + w.y * (c - a));
          dense.normals.push_back(n);
        }
      }
  }
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    dense.positions.push_back(mesh.vertices[v]);
    dense.normals.push_back(glm::normalize(vertex_normals[v]));
  }
  dense.radii = surfels::estimate_radii(dense.positions, 6);
  spheremap::Parameterization exact = param;
  exact.directions.clear();
  for (const Vec3& p : dense.positions) exact.directions.push_back(glm::normalize(p - param.frame.center));
  dense.colours = tx::map_textures(dense, exact, {}, textures).colours;
  return dense;
}

/// Eight back-facing surfels (culled, never drawn) at the corners of a box round the star, so
/// every render frames the same box whatever the splats' radii.
surfels::SurfelCloud with_frame(surfels::SurfelCloud m) {
  for (int k = 0; k < 8; ++k) {
    m.positions.emplace_back(k & 1 ? 0.52 : -0.52, k & 2 ? 0.52 : -0.52, k & 4 ? 0.52 : -0.52);
    m.normals.emplace_back(0, 0, -1);
    m.radii.push_back(0.0);
    if (!m.colours.empty()) m.colours.emplace_back(0.0);
  }
  return m;
}

tx::RgbImage render(const surfels::SurfelCloud& m) {
  const surfels::SurfelCloud framed = with_frame(m);
  tx::SplatInput in{&framed.positions, &framed.normals, &framed.radii, &framed.colours};
  tx::RenderOptions options;
  options.width = options.height = 600;
  options.view = parse_view("30,20");
  return tx::render_surfels(in, options);
}

/// Mean absolute difference per channel of the two images averaged over blocks of `block`^2
/// pixels, over the blocks whose pixels and their neighbours `margin` pixels round are all
/// covered by the reference (inside its silhouette).
double mean_difference(const tx::RgbImage& image, const tx::RgbImage& reference, int block, int margin) {
  auto covered = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < reference.width && y < reference.height &&
           std::isfinite(reference.depth[std::size_t(y) * std::size_t(reference.width) + std::size_t(x)]);
  };
  double sum = 0.0;
  std::size_t count = 0;
  for (int y0 = 0; y0 + block <= reference.height; y0 += block)
    for (int x0 = 0; x0 + block <= reference.width; x0 += block) {
      bool inside = true;
      for (int y = y0 - margin; y < y0 + block + margin && inside; ++y)
        for (int x = x0 - margin; x < x0 + block + margin && inside; ++x) inside = covered(x, y);
      if (!inside) continue;
      glm::dvec3 d(0.0);
      for (int y = y0; y < y0 + block; ++y)
        for (int x = x0; x < x0 + block; ++x) d += image.at(x, y) - reference.at(x, y);
      d = glm::abs(d) / double(block * block);
      sum += d.x + d.y + d.z;
      count += 3;
    }
  return sum / double(std::max<std::size_t>(count, 1));
}

/// Pixels covered in one image and not in the other.
std::size_t coverage_difference(const tx::RgbImage& a, const tx::RgbImage& b) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < a.depth.size(); ++k) n += std::isfinite(a.depth[k]) != std::isfinite(b.depth[k]) ? 1 : 0;
  return n;
}

TEST_F(Upsample, AutoRendersTheTextureLikeADenseModelOnTheSamePixels) {
  const tx::UpsampleResult up = upsample({});
  EXPECT_FALSE(up.capped);
  EXPECT_GT(up.refined, star_->cloud.size() / 2);
  EXPECT_GT(up.texels_before, 5.0);
  EXPECT_DOUBLE_EQ(up.texels_after, 1.0);
  const surfels::SurfelCloud upsampled = joined(star_->cloud, up.inserted.surfels);
  const tx::RgbImage original = render(star_->cloud), refined = render(upsampled),
                     reference = render(dense_star(star_->param, *point_textures_, 2)),
                     finer = render(dense_star(star_->param, *point_textures_, 3));
  // Compared in blocks of 2 x 2 pixels inside the silhouette. The threshold is the reference's
  // own sampling noise times 3: how far a reference twice as dense again (19 x) is from it.
  const double noise = mean_difference(finer, reference, 2, 2), before = mean_difference(original, reference, 2, 2),
               after = mean_difference(refined, reference, 2, 2);
  std::cout << "mean |difference| to the 9x reference: original " << before << ", upsampled " << after
            << "; the 19x reference " << noise << "\n";
  EXPECT_LT(noise, 0.04);
  EXPECT_LT(after, 3.0 * noise);
  EXPECT_GT(before, 4.0 * noise);
  // The inserted surfels lie in the original splats' envelope: the same pixels are covered.
  EXPECT_LT(coverage_difference(original, refined), original.covered() / 500) << original.covered();
}

TEST_F(Upsample, InsertedSurfelsFormOneLayerWithTheOriginals) {
  const tx::UpsampleResult up = upsample({.factor = 3.0});
  ASSERT_GT(up.inserted.size(), star_->cloud.size());
  const surfels::SurfelCloud all = joined(star_->cloud, up.inserted.surfels);
  std::vector<Vec3> directions = star_->param.directions;
  directions.insert(directions.end(), up.inserted.directions.begin(), up.inserted.directions.end());
  // Still one closed genus-0 surface to the surface check, and the map stays one to one: a
  // second layer would fold over the first.
  const surfelgraph::SurfaceFans fans = surfelgraph::build_surface_fans(all.positions, all.normals);
  const surfelgraph::SurfaceCheck check = surfelgraph::check_surface(fans, all.positions, all.normals);
  EXPECT_TRUE(check.closed_genus0()) << check.summary();
  const spheremap::QualityReport q =
      spheremap::measure_quality(all.positions, all.normals, directions, nullptr, nullptr, &fans);
  EXPECT_EQ(q.folded, 0u) << q.summary();
  EXPECT_EQ(q.coincident, 0u) << q.summary();
  // No inserted surfel sits on another or on an original: each cell is filled once.
  const surfels::NeighborQuery tree{std::span<const Vec3>(all.positions)};
  std::size_t crowded = 0;
  for (std::size_t k = 0; k < up.inserted.size(); ++k) {
    const auto nn = tree.knn(up.inserted.surfels.positions[k], 2);
    crowded += std::sqrt(nn[1].distance_squared) < 0.2 * up.inserted.surfels.radii[k] ? 1 : 0;
  }
  EXPECT_EQ(crowded, 0u);
}

TEST_F(Upsample, InsertedSurfelsInterpolateTheParameterization) {
  const tx::UpsampleResult up = upsample({.factor = 3.0});
  ASSERT_GT(up.inserted.size(), 0u);
  double worst_direction = 0.0, worst_uv = 0.0;
  for (std::size_t k = 0; k < up.inserted.size(); ++k) {
    const Vec3 exact = glm::normalize(up.inserted.surfels.positions[k] - star_->param.frame.center);
    const double err = mapping_test::angle_between(exact, up.inserted.directions[k]);
    worst_direction = std::max(worst_direction, err);
    const Vec2 uv = spheremap::default_uv(star_->param.frame.angles(up.inserted.directions[k]), star_->param.layout);
    worst_uv = std::max(worst_uv, glm::length(uv - up.inserted.uvs[k]));
    EXPECT_EQ(up.inserted.flags[k], surfels::kFlagsInserted | surfels::kFlagsMapped) << k;
  }
  // Radial map of a polyhedron: the interpolated direction is the radial one to within a
  // fraction of the surfel spacing on the sphere (about 0.03 rad).
  EXPECT_LT(worst_direction, 0.01);
  EXPECT_LT(worst_uv, 1e-9);
}

TEST_F(Upsample, SameSurfelsOnOneAndTwoThreads) {
  const int threads = thread_count();
  set_thread_count(1);
  const tx::UpsampleResult one = upsample({.factor = 2.5});
  set_thread_count(2);
  const tx::UpsampleResult two = upsample({.factor = 2.5});
  set_thread_count(threads);
  ASSERT_GT(one.inserted.size(), 0u);
  EXPECT_EQ(one.inserted.parent, two.inserted.parent);
  EXPECT_EQ(one.inserted.surfels.positions, two.inserted.surfels.positions);
  EXPECT_EQ(one.inserted.surfels.normals, two.inserted.surfels.normals);
  EXPECT_EQ(one.inserted.surfels.colours, two.inserted.surfels.colours);
  EXPECT_EQ(one.inserted.uvs, two.inserted.uvs);
}

TEST_F(Upsample, TheBudgetWidensAutoAndRefusesAFactor) {
  const std::size_t n = star_->cloud.size();
  const tx::UpsampleResult capped = upsample({.factor = std::nullopt, .max_surfels = 3 * n});
  EXPECT_TRUE(capped.capped);
  EXPECT_GT(capped.spacing_scale, 1.0);
  EXPECT_LE(n + capped.inserted.size(), 3 * n);
  EXPECT_GT(n + capped.inserted.size(), 5 * n / 2); // widened just enough, not to nothing
  try {
    (void)upsample({.factor = 8.0, .max_surfels = 3 * n});
    FAIL() << "a factor over the budget was applied";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("--max-surfels"), std::string::npos) << e.what();
  }
}

TEST_F(Upsample, CancelledByTheInterrupter) {
  struct StopAtOnce : Interrupter {
    bool was_interrupted(double) override { return true; }
  } stop;
  EXPECT_THROW((void)upsample({}, &stop), Cancelled);
}

TEST_F(Upsample, OriginalsKeepEveryStoredValue) {
  // The star as an SFL scene with compressed normals, mapped; then upsampled.
  sfl::Scene scene = surfels::scene_from_cloud(star_->cloud);
  sfl::PropertySet props = scene.sets[0].properties();
  props.set_normal_compression(sfl::NormalCompression::Cubic32);
  props.add(sfl::Property::Flags);
  scene.sets[0].set_properties(props);
  {
    auto flags = scene.sets[0].mutable_default_resolution().mutable_flags();
    for (std::size_t i = 0; i < flags.size(); ++i) flags[i] = std::uint32_t(i % 3); // Pointshop3D selections
  }
  surfels::store_directions(scene, star_->param.directions);
  tx::store_result(scene, star_->mapping);
  const sfl::Scene input = sfl::read_memory(sfl::write_memory(scene));
  sfl::Scene output = input;
  const tx::UpsampleResult up = upsample({.factor = 2.0});
  ASSERT_GT(up.inserted.size(), 0u);
  surfels::insert_surfels(output, up.inserted);
  const sfl::Scene written = sfl::read_memory(sfl::write_memory(output));
  const sfl::Resolution &before = input.sets[0].default_resolution(), &after = written.sets[0].default_resolution();
  const std::size_t n = before.size();
  ASSERT_EQ(after.size(), n + up.inserted.size());
  EXPECT_EQ(written.sets[0].properties(), input.sets[0].properties());
  // Every original's every value, and its compressed normal code, is the input's.
  for (const sfl::Property p : before.columns())
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < before.view(p).components; ++c)
        ASSERT_EQ(before.value(p, i, c), after.value(p, i, c)) << "property " << int(p) << " surfel " << i;
  ASSERT_EQ(before.normal_codes().size(), n);
  ASSERT_EQ(after.normal_codes().size(), n + up.inserted.size());
  EXPECT_TRUE(std::equal(before.normal_codes().begin(), before.normal_codes().end(), after.normal_codes().begin()));
  // The inserted ones carry the flag and no Pointshop3D selection; only they do.
  EXPECT_EQ(surfels::inserted_surfel_count(written), up.inserted.size());
  const auto flags = after.flags();
  for (std::size_t k = 0; k < up.inserted.size(); ++k) EXPECT_EQ(flags[n + k], up.inserted.flags[k]);
}

TEST(UpsampleFactor, AutoOrANumberInRange) {
  EXPECT_EQ(tx::parse_upsample_factor("auto"), std::nullopt);
  EXPECT_EQ(tx::parse_upsample_factor("4"), 4.0);
  EXPECT_EQ(tx::parse_upsample_factor("2.5"), 2.5);
  for (const char* bad : {"0", "1", "-3", "nan", "inf", "33", "1e9", "", "four", "4x", "auto2"}) {
    try {
      (void)tx::parse_upsample_factor(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage) << bad;
    }
  }
}

} // namespace
