// Tutte embedding of the surfel graph: a sphere maps close to itself (the cotangent weights
// are nearly conformal, the balancing and the rotation undo the Möbius freedom), a horseshoe
// and the spot model map without a flipped triangle where radial projection folds them, the
// graph is a sphere's, and the pipeline's fallback to it.
#include "levelset/spheremap/tutte_embedding.h"
#include "levelset/base/error.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/spheremap/repair.h"
#include "levelset/surfels/xyzn.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::surfelgraph;
using namespace levelset::spheremap;

namespace {

using mapping_test::angle_between;

std::size_t flipped_triangles(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                              const std::vector<Vec3>& directions) {
  return measure_mesh_quality(mesh, normals, directions).flipped;
}

/// A shared model's surfels and mesh, or nothing where the shared data is not there.
std::optional<std::pair<SurfelCloud, TriangleMesh>> meshed_test_model(const std::string& name) {
  const std::string xyzn = mapping_test::test_model(name + ".xyzn");
  if (!std::filesystem::exists(xyzn)) return std::nullopt;
  return std::pair{read_xyzn(xyzn), read_off(mapping_test::test_model(name + ".off"))};
}

std::vector<Vec3> radial(const std::vector<Vec3>& positions) {
  const Vec3 c = centroid(positions);
  std::vector<Vec3> d;
  for (const Vec3& p : positions) d.push_back(glm::normalize(p - c));
  return d;
}

/// The Tutte embedding of a convex synthetic model, measured on its mesh (which the radial
/// projection, one-to-one there, checks first); the graph must be a sphere's.
MeshQuality convex_model_embedding(const mapping_test::MeshedModel& m, TutteStats& stats) {
  const TriangleMesh mesh{m.surfels.positions, m.triangles};
  EXPECT_EQ(flipped_triangles(mesh, m.surfels.normals, radial(m.surfels.positions)), 0u);
  const std::vector<Vec3> d = tutte_directions(m.surfels.positions, m.surfels.normals, Vec3(0.0), nullptr, &stats);
  EXPECT_EQ(std::int64_t(m.surfels.size()) - std::int64_t(stats.edges) + std::int64_t(stats.faces), 2);
  return measure_mesh_quality(mesh, m.surfels.normals, d);
}

} // namespace

TEST(TutteEmbedding, SphereMapsCloseToItself) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(3000, 2.0);
  const SurfaceFans fans = build_surface_fans(m.positions, m.normals);
  TutteStats stats;
  const std::vector<Vec3> d = tutte_directions(m.positions, m.normals, Vec3(0.0), nullptr, &stats);
  ASSERT_EQ(d.size(), m.size());
  double worst = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_NEAR(glm::length(d[i]), 1.0, 1e-12);
    const double error = angle_between(d[i], m.positions[i]);
    worst = std::max(worst, error);
    sum += error;
  }
  // The cotangent weights' map (kept: it folds nothing) is within 0.02 rad (mean 0.016); the
  // mean value weights' was within 0.16 (mean 0.05).
  EXPECT_TRUE(stats.cotangent);
  EXPECT_EQ(stats.folded_cotangent, 0u);
  EXPECT_LT(worst, 0.03);
  EXPECT_LT(sum / double(m.size()), 0.02);
  // The graph's rings are a sphere's rotation system, and every surfel is reached.
  EXPECT_EQ(std::int64_t(m.size()) - std::int64_t(stats.edges) + std::int64_t(stats.faces), 2);
  EXPECT_EQ(stats.unreachable, 0u);
  EXPECT_LT(stats.centroid_offset, 1e-5);
  const std::vector<std::uint8_t> folded = find_folds(fans, d);
  EXPECT_EQ(std::count(folded.begin(), folded.end(), std::uint8_t{1}), 0);
}

TEST(TutteEmbedding, HorseshoeMapsWithoutFlipsWhereRadialFolds) {
  const mapping_test::MeshedModel m = mapping_test::horseshoe(1.2);
  const TriangleMesh mesh{m.surfels.positions, m.triangles};
  EXPECT_GT(flipped_triangles(mesh, m.surfels.normals, radial(m.surfels.positions)), 1000u);
  const std::vector<Vec3> d = tutte_directions(m.surfels.positions, m.surfels.normals, centroid(m.surfels.positions));
  EXPECT_EQ(flipped_triangles(mesh, m.surfels.normals, d), 0u);
}

// A real model whose radial projection folds (spot: a cow with legs, ears and horns).
TEST(TutteEmbedding, SpotMapsWithoutFlips) {
  const auto model = meshed_test_model("spot");
  if (!model) FAIL() << "bundled test model missing: tests/data/models/spot.xyzn";
  const auto& [m, mesh] = *model;
  EXPECT_GT(flipped_triangles(mesh, m.normals, radial(m.positions)), 100u);
  ParameterizationOptions o;
  o.projection = SphereProjection::Tutte;
  ProjectionStats stats;
  const Parameterization p = parameterize(TrackedSurface{m.positions, m.normals}, o, nullptr, &stats);
  EXPECT_EQ(p.projection, SphereProjection::Tutte);
  EXPECT_EQ(flipped_triangles(mesh, m.normals, p.directions), 0u);
  EXPECT_EQ(std::int64_t(m.size()) - std::int64_t(stats.tutte.edges) + std::int64_t(stats.tutte.faces), 2);
  // Rotated onto the radial directions: the default pole and seam keep their place on the model.
  double sum = 0.0;
  const std::vector<Vec3> r = radial(m.positions);
  for (std::size_t i = 0; i < m.size(); ++i) sum += angle_between(p.directions[i], r[i]);
  EXPECT_LT(sum / double(m.size()), 0.5);
}

// Camel: its fans' graph has handles where legs and the neck are thin (surfels - edges + faces
// = -46 after the local steps). The cuts along shortest non-separating cycles of faces and the
// chords make it a sphere's triangulation, which the embedding then maps with 14 flipped
// triangles of the model's mesh once its edges follow the ridges (334 with the shortest edges,
// 3888 with the handles left in it).
TEST(TutteEmbedding, CamelGraphBecomesASpheresTriangulation) {
  const auto model = meshed_test_model("camel");
  if (!model) FAIL() << "bundled test model missing: tests/data/models/camel.xyzn";
  const auto& [m, mesh] = *model;
  TutteStats stats;
  const std::vector<Vec3> d = tutte_directions(m.positions, m.normals, centroid(m.positions), nullptr, &stats);
  EXPECT_GT(stats.handle_cuts, 10u);
  EXPECT_EQ(std::int64_t(m.size()) - std::int64_t(stats.edges) + std::int64_t(stats.faces), 2);
  EXPECT_EQ(2 * stats.edges, 3 * stats.faces); // every face a triangle
  EXPECT_EQ(stats.unreachable, 0u);
  EXPECT_LT(flipped_triangles(mesh, m.normals, d), 20u);
}

// Camel's ears are 0.001 thick and stand just in front of its head: the nearest surfels to an
// ear's were the head's, the fans joined the two sheets and the map folded the ear (triangles
// 3e-5 rad across flipped). Now every triangle that flips is one the conformal map crowds into
// the legs, under 1e-7 rad across, where the double-precision directions hardly resolve it.
TEST(TutteEmbedding, CamelFlipsOnlyWhereItsLegsAreCrowded) {
  const auto model = meshed_test_model("camel");
  if (!model) FAIL() << "bundled test model missing: tests/data/models/camel.xyzn";
  const auto& [m, mesh] = *model;
  const std::vector<Vec3> d = tutte_directions(m.positions, m.normals, centroid(m.positions), nullptr, nullptr);
  std::size_t flipped = 0;
  double widest = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = d[t[0]], &b = d[t[1]], &c = d[t[2]];
    const Vec3 normals = m.normals[t[0]] + m.normals[t[1]] + m.normals[t[2]];
    const bool surface = glm::dot(glm::cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                                             mesh.vertices[t[2]] - mesh.vertices[t[0]]), normals) >= 0.0;
    const double orientation = glm::dot(glm::cross(b - a, c - a), a + b + c);
    if (orientation == 0.0 || surface == (orientation > 0.0)) continue; // collapsed or kept
    ++flipped;
    widest = std::max({widest, glm::length(b - a), glm::length(c - b), glm::length(a - c)});
  }
  EXPECT_EQ(flipped, flipped_triangles(mesh, m.normals, d)); // the quality measure's orientation rule
  EXPECT_GT(flipped, 0u);
  EXPECT_LT(widest, 1e-7);
}

// A sharp ridge sampled with rows close to it: the shortest edges cross the ridge and chamfer
// it, the mesh's triangles run along it, long and obtuse. Flipped to the diagonals that fit
// the normals (and then intrinsically to Delaunay), the graph's map keeps the mesh's angles:
// 95th percentile of the angle distortion 5.0 degrees, 15.8 with the shortest edges.
TEST(TutteEmbedding, RidgeIsNotChamferedByTheGraph) {
  TutteStats stats;
  const MeshQuality q = convex_model_embedding(mapping_test::ridged_bicone(48, 0.08), stats);
  EXPECT_GE(stats.normal_flips, 48u); // at least one per rim segment
  EXPECT_GT(stats.delaunay_flips, 0u);
  EXPECT_EQ(q.flipped, 0u);
  EXPECT_LT(q.angle_distortion_p95, 8.0);
  EXPECT_LT(q.angle_distortion_mean, 2.5);
}

// A disc 0.02 thick sampled every 0.08: the intrinsic flips wrap edges round its rim, where a
// fold of the unfolded triangles would leave negative weights (14.7 degrees mean angle
// distortion where such flips were refused).
TEST(TutteEmbedding, ThinDiscRimKeepsItsAngles) {
  TutteStats stats;
  const MeshQuality q = convex_model_embedding(mapping_test::thin_disc(), stats);
  EXPECT_EQ(q.flipped, 0u);
  EXPECT_LT(q.angle_distortion_mean, 2.5);
  EXPECT_LT(q.angle_distortion_p95, 6.0);
}

// Triceratops: its horns, frill and toes are sharp at its sampling. The embedding alone flips
// 9 triangles of its mesh (22 with the shortest edges' graph, whose chamfers turn surfels on
// the ridges into false cone points: angles summing to 301 degrees about one); two more are
// flat, a vertex on the opposite side, and not measured.
TEST(TutteEmbedding, TriceratopsFlipsFewMeshTriangles) {
  const auto model = meshed_test_model("triceratops");
  if (!model) FAIL() << "bundled test model missing: tests/data/models/triceratops.xyzn";
  const auto& [m, mesh] = *model;
  TutteStats stats;
  const std::vector<Vec3> d = tutte_directions(m.positions, m.normals, centroid(m.positions), nullptr, &stats);
  EXPECT_GT(stats.normal_flips, 1000u);
  const MeshQuality q = measure_mesh_quality(mesh, m.normals, d);
  EXPECT_EQ(q.degenerate, 2u);
  EXPECT_LE(q.flipped, 10u);
  EXPECT_LT(q.angle_distortion_mean, 7.0);
}

TEST(TutteEmbedding, BadInputAndCancellation) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(500);
  const std::vector<Vec3> fewer(m.positions.begin(), m.positions.end() - 1);
  EXPECT_THROW((void)tutte_directions(fewer, m.normals, Vec3(0.0)), levelset::Error);
  const std::vector<Vec3> three(m.positions.begin(), m.positions.begin() + 3);
  EXPECT_THROW((void)tutte_directions(three, std::vector<Vec3>(m.normals.begin(), m.normals.begin() + 3), Vec3(0.0)),
               levelset::Error);
  struct Cancel : Interrupter {
    bool was_interrupted(double) override { return true; }
  } cancel;
  EXPECT_THROW((void)tutte_directions(m.positions, m.normals, Vec3(0.0), &cancel), Cancelled);
}

// The pipeline tries the Tutte embedding first when the chosen projection folds, and stops
// there when it leaves no folded surfel (the harmonic fallback does not run).
TEST(TutteEmbedding, PipelineFallsBackToItFirst) {
  const mapping_test::MeshedModel m = mapping_test::horseshoe(1.2);
  PipelineOptions o;
  o.first = FirstEvolution::None;
  o.sphere.projection = SphereProjection::Radial;
  o.repair_folds = false;
  const ModelParameterization r = parameterize_model(m.surfels, o);
  ASSERT_EQ(r.fallbacks.size(), 1u);
  EXPECT_EQ(r.fallbacks[0].projection, SphereProjection::Tutte);
  EXPECT_TRUE(r.fallbacks[0].kept);
  EXPECT_EQ(r.fallbacks[0].folded, 0u);
  EXPECT_EQ(r.param.projection, SphereProjection::Tutte);
  EXPECT_TRUE(r.tutte.has_value());
  EXPECT_FALSE(r.harmonic.has_value());
  const TriangleMesh mesh{m.surfels.positions, m.triangles};
  EXPECT_EQ(flipped_triangles(mesh, m.surfels.normals, r.param.directions), 0u);
}
