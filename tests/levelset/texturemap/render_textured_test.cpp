// Textured splats (render_surfels with SurfelTexturing): texture detail finer than a surfel,
// checked against a densely sampled model of the same surface drawn one colour per surfel.
#include "levelset/base/error.h"
#include "levelset/surfels/mesh.h"
#include "levelset/surfels/xyzn.h"
#include "levelset/texturemap/map.h"
#include "levelset/texturemap/render.h"
#include "support/test_models.h"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <map>
#include <string>
#include <tuple>

using namespace levelset;
using namespace levelset::texturemap;
using levelset::surfels::SurfelCloud;

namespace {

const std::string kGrid = std::string(SURFELTEX_TEST_DATA_DIR) + "/textures/uv_grid_numbered.png";

/// The bundled star (12290 surfels, the vertices of its mesh) and its mesh: a cube core with six
/// pyramidal spikes, star-shaped about the origin.
SurfelCloud star() {
  return surfels::read_xyzn(mapping_test::test_model("star.xyzn"));
}

/// The star's mesh sampled `m` x `m` times denser: the barycentric lattice of order m on every
/// triangle (shared points once), normals of the face, radii from the spacing.
SurfelCloud dense_star(int m) {
  const surfels::TriangleMesh mesh = surfels::read_off(mapping_test::test_model("star.off"));
  SurfelCloud cloud;
  std::map<std::tuple<long, long, long>, bool> seen;
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Vec3 normal = glm::normalize(glm::cross(b - a, c - a));
    for (int i = 0; i <= m; ++i)
      for (int j = 0; i + j <= m; ++j) {
        const Vec3 p = a + (double(i) / m) * (b - a) + (double(j) / m) * (c - a);
        const auto key =
            std::make_tuple(std::lround(p.x * 1e7), std::lround(p.y * 1e7), std::lround(p.z * 1e7));
        if (!seen.emplace(key, true).second) continue;
        cloud.positions.push_back(p);
        cloud.normals.push_back(normal);
      }
  }
  cloud.radii = surfels::estimate_radii(cloud.positions);
  return cloud;
}

/// The radial parameterization about the origin (the star is star-shaped about it).
spheremap::Parameterization radial(const SurfelCloud& cloud) {
  spheremap::Parameterization p;
  for (const Vec3& x : cloud.positions)
    p.directions.push_back(glm::normalize(x));
  return p;
}

struct Mapped {
  SurfelCloud cloud;
  MapResult result;
};

Mapped map_grid(SurfelCloud cloud, const TextureSet& textures) {
  const MapResult r = map_textures(cloud, radial(cloud), {}, textures);
  cloud.colours = r.colours;
  return {std::move(cloud), r};
}

RenderOptions unlit(const std::string& view) {
  RenderOptions o;
  o.width = o.height = 480;
  o.view = parse_view(view);
  o.ambient = 1.0;       // the colours themselves: the sparse and the dense star have other normals
  o.frame_padding = 0.0; // both stars framed alike, whatever their splat sizes
  return o;
}

RgbImage per_surfel(const Mapped& m, const RenderOptions& o) {
  return render_surfels({&m.cloud.positions, &m.cloud.normals, &m.cloud.radii, &m.cloud.colours},
                        o);
}

/// The dense star's per-surfel render at 3 x 3 samples per pixel, averaged (a pixel covered
/// where its centre sample is): the reference, without the aliasing of one sample per pixel.
RgbImage reference(const Mapped& dense, RenderOptions o) {
  constexpr int kSamples = 3;
  const int width = o.width, height = o.height;
  o.width *= kSamples;
  o.height *= kSamples;
  const RgbImage fine = per_surfel(dense, o);
  RgbImage out;
  out.width = width;
  out.height = height;
  out.pixels.assign(std::size_t(width) * std::size_t(height) * 3, 0.0f);
  out.depth.assign(std::size_t(width) * std::size_t(height), 0.0f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t k = std::size_t(y) * std::size_t(width) + std::size_t(x);
      for (int sy = 0; sy < kSamples; ++sy)
        for (int sx = 0; sx < kSamples; ++sx) {
          const glm::dvec3 c = fine.at(kSamples * x + sx, kSamples * y + sy);
          for (int ch = 0; ch < 3; ++ch)
            out.pixels[3 * k + std::size_t(ch)] += float(c[ch] / (kSamples * kSamples));
        }
      out.depth[k] = fine.depth[std::size_t(kSamples * y + 1) * std::size_t(fine.width) +
                                std::size_t(kSamples * x + 1)];
    }
  return out;
}

RgbImage textured(const Mapped& m, const SurfelTexturing& t, const TextureSet& textures,
                  const RenderOptions& o) {
  SplatInput in{&m.cloud.positions, &m.cloud.normals, &m.cloud.radii, &m.cloud.colours};
  in.texturing = &t;
  in.textures = &textures;
  return render_surfels(in, o);
}

SurfelTexturing texturing_of(const Mapped& m) {
  return {m.result.mapping.texture, m.result.mapping.uv,
          estimate_uv_gradients(m.cloud.positions, m.cloud.normals, m.result.mapping.uv,
                                m.result.mapping.texture)};
}

/// Mean absolute difference per channel over the pixels both images cover, in rows [y0, y1).
double mean_difference(const RgbImage& a, const RgbImage& b, int y0 = 0, int y1 = -1) {
  if (y1 < 0) y1 = a.height;
  double sum = 0.0;
  std::size_t count = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < a.width; ++x) {
      const std::size_t k = std::size_t(y) * std::size_t(a.width) + std::size_t(x);
      if (!std::isfinite(a.depth[k]) || !std::isfinite(b.depth[k])) continue;
      const glm::dvec3 d = glm::abs(a.at(x, y) - b.at(x, y));
      sum += (d.x + d.y + d.z) / 3.0;
      ++count;
    }
  return count > 0 ? sum / double(count) : 1.0;
}

class TexturedStar : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    textures_ = new TextureSet();
    textures_->load(0, kGrid);
    sparse_ = new Mapped(map_grid(star(), *textures_));
    dense_ = new Mapped(map_grid(dense_star(4), *textures_));
    texturing_ = new SurfelTexturing(texturing_of(*sparse_));
  }
  static void TearDownTestSuite() {
    delete texturing_;
    delete dense_;
    delete sparse_;
    delete textures_;
  }
  static TextureSet* textures_;
  static Mapped *sparse_, *dense_;
  static SurfelTexturing* texturing_;
};
TextureSet* TexturedStar::textures_ = nullptr;
Mapped* TexturedStar::sparse_ = nullptr;
Mapped* TexturedStar::dense_ = nullptr;
SurfelTexturing* TexturedStar::texturing_ = nullptr;

} // namespace

TEST_F(TexturedStar, MatchesTheDenseModel) {
  ASSERT_GT(dense_->cloud.size(), 10 * sparse_->cloud.size());
  const RenderOptions o = unlit("35,20");
  const RgbImage reference = ::reference(*dense_, o);
  const RgbImage coarse = per_surfel(*sparse_, o);
  const RgbImage fine = textured(*sparse_, *texturing_, *textures_, o);
  EXPECT_GT(double(fine.covered()), 0.2 * 480 * 480);
  const double coarse_error = mean_difference(coarse, reference),
               fine_error = mean_difference(fine, reference);
  std::printf("mean |difference| to the dense star: per surfel %.4f, textured %.4f\n", coarse_error,
              fine_error);
  // What one colour per surfel loses against the dense star, the textured splats must mostly
  // recover: the rest is the blur of the MIP filter and the reference's own per-pixel sampling
  // (its silhouette and creases from other normals and radii).
  EXPECT_LT(fine_error, 0.6 * coarse_error);
}

TEST_F(TexturedStar, NoSmearAcrossTheSeam) {
  // Seen from +x the seam phi = 0 (v = 0 / 1) is the middle row of the image, along the +x spike.
  const RenderOptions o = unlit("right");
  const RgbImage reference = ::reference(*dense_, o);
  const RgbImage coarse = per_surfel(*sparse_, o);
  const RgbImage fine = textured(*sparse_, *texturing_, *textures_, o);
  const int y0 = o.height / 2 - 6, y1 = o.height / 2 + 6;
  const double strip = mean_difference(fine, reference, y0, y1),
               overall = mean_difference(fine, reference);
  std::printf(
      "textured, mean |difference|: seam strip %.4f, whole view %.4f (per surfel: strip %.4f)\n",
      strip, overall, mean_difference(coarse, reference, y0, y1));
  // A smear (splats beside the seam looking the whole texture up across it) would make the
  // strip the worst part of the view.
  EXPECT_LT(strip, 1.25 * overall);
  EXPECT_LT(strip, 0.6 * mean_difference(coarse, reference, y0, y1));
}

TEST(TexturedRender, RejectsMismatchedTexturing) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(100);
  TextureSet textures;
  SurfelTexturing t;
  t.uvs.assign(99, Vec2(0.0));
  t.texture_ids.assign(100, 0);
  t.gradients.assign(100, {});
  SplatInput in{&s.positions, &s.normals, &s.radii, nullptr};
  in.texturing = &t;
  in.textures = &textures;
  EXPECT_THROW((void)render_surfels(in), Error);
  t.uvs.assign(100, Vec2(0.0));
  in.textures = nullptr;
  EXPECT_THROW((void)render_surfels(in), Error);
}

TEST(TexturedRender, UnloadedTextureKeepsTheSurfelColour) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(2000);
  const std::vector<glm::dvec3> red(s.size(), glm::dvec3(1, 0, 0));
  TextureSet textures; // texture 0 not loaded
  SurfelTexturing t{std::vector<std::uint8_t>(s.size(), 0), std::vector<Vec2>(s.size(), Vec2(0.5)),
                    std::vector<UvGradient>(s.size())};
  SplatInput in{&s.positions, &s.normals, &s.radii, &red};
  in.texturing = &t;
  in.textures = &textures;
  RenderOptions o;
  o.width = o.height = 40;
  o.ambient = 1.0;
  const RgbImage img = render_surfels(in, o);
  EXPECT_NEAR(img.at(20, 20).x, 1.0, 1e-5);
  EXPECT_NEAR(img.at(20, 20).y, 0.0, 1e-5);
  EXPECT_EQ(img.at(0, 0), glm::dvec3(1, 1, 1));
}
