// Coarse-to-fine embedding of the surfel graph: its progressive mesh undoes to the graph, a
// sphere maps close to itself, thin parts that the Tutte embedding crowds below the stored
// float angles stay one-to-one as stored (a synthetic ball with fingers, camel), and the
// pipeline falls back to it where the Tutte embedding folds as stored.
#include "levelset/spheremap/hierarchical_embedding.h"
#include "levelset/base/error.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/spheremap/repair.h"
#include "levelset/surfels/xyzn.h"
#include "levelset/spheremap/tutte_embedding.h"
#include "progressive_mesh.h"
#include "levelset/surfelgraph/surfel_graph.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::surfelgraph;
using namespace levelset::spheremap;

namespace {

using mapping_test::angle_between;

/// The directions as the file stores them (float angles).
std::vector<Vec3> as_stored(const std::vector<Vec3>& directions) { return round_to_stored(directions); }

/// A ring rotated to start at its smallest member, so rings compare as cycles.
detail::Ring canonical(detail::Ring r) {
  std::rotate(r.begin(), std::min_element(r.begin(), r.end()), r.end());
  return r;
}

} // namespace

TEST(ProgressiveMesh, UndoingTheCollapsesGivesTheGraphBack) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(1500);
  const SurfaceFans fans = build_surface_fans(m.positions, m.normals);
  SurfelGraphStats graph_stats;
  const SurfelGraph graph = planar_surfel_graph(fans, m.positions, m.normals, nullptr, graph_stats);
  const std::vector<detail::Ring> original = detail::triangulated_sphere(graph);
  std::vector<detail::Ring> rings = original;
  detail::SimplificationStats stats;
  const std::vector<detail::Collapse> history = detail::simplify_to_tetrahedron(rings, m.positions, nullptr, stats);
  EXPECT_EQ(history.size(), m.size() - 4);
  EXPECT_EQ(stats.relaxed, 0u); // a sphere's graph simplifies without turning a triangle over
  std::size_t left = 0;
  for (const detail::Ring& r : rings) {
    if (r.empty()) continue;
    ++left;
    EXPECT_EQ(r.size(), 3u);
  }
  EXPECT_EQ(left, 4u);
  for (std::size_t h = history.size(); h-- > 0;) detail::undo_collapse(rings, history[h]);
  for (std::size_t i = 0; i < m.size(); ++i) EXPECT_EQ(canonical(rings[i]), canonical(original[i])) << "surfel " << i;
}

TEST(ProgressiveMesh, RefusesAGraphThatIsNoSphere) {
  // Two tetrahedra (V - E + F = 4), rings counter-clockwise seen from outside.
  SurfelGraph two;
  const std::vector<std::vector<std::uint32_t>> rings{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (std::uint32_t copy = 0; copy < 2; ++copy)
    for (const auto& r : rings) {
      for (std::uint32_t j : r) two.members.push_back(j + 4 * copy);
      two.offsets.push_back(std::uint32_t(two.members.size()));
    }
  const SurfelGraph one{{0, 3, 6, 9, 12}, {1, 2, 3, 0, 3, 2, 0, 1, 3, 0, 2, 1}, {}, {}, {}};
  EXPECT_NO_THROW((void)detail::triangulated_sphere(one));
  EXPECT_THROW((void)detail::triangulated_sphere(two), levelset::Error);
  // A ring whose triangle is not in its neighbours' rings (one ring reversed).
  SurfelGraph twisted{{0, 3, 6, 9, 12}, {3, 2, 1, 0, 3, 2, 0, 1, 3, 0, 2, 1}, {}, {}, {}};
  EXPECT_THROW((void)detail::triangulated_sphere(twisted), levelset::Error);
}

TEST(HierarchicalEmbedding, SphereMapsCloseToItself) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(2000, 2.0);
  HierarchicalStats stats;
  const std::vector<Vec3> d = hierarchical_directions(m.positions, m.normals, Vec3(0.0), nullptr, &stats);
  ASSERT_EQ(d.size(), m.size());
  double worst = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_NEAR(glm::length(d[i]), 1.0, 1e-12);
    const double error = angle_between(d[i], m.positions[i]);
    worst = std::max(worst, error);
    sum += error;
  }
  // Within 0.09 rad (mean 0.063): the relaxation leaves a slow twist (the Tutte embedding's
  // map is within 0.02), though no triangle is distorted by more than a degree.
  EXPECT_LT(worst, 0.12);
  EXPECT_LT(sum / double(m.size()), 0.08);
  EXPECT_EQ(stats.collapses, m.size() - 4);
  EXPECT_LT(stats.energy, 1.01 * std::pow(2.0, 1.1)); // an isometry up to scale: 2^(1 + theta)
  const std::vector<std::uint8_t> folded = find_folds(build_surface_fans(m.positions, m.normals), d);
  EXPECT_EQ(std::count(folded.begin(), folded.end(), std::uint8_t{1}), 0);
}

TEST(HierarchicalEmbedding, HorseshoeMapsWithoutFlips) {
  const mapping_test::MeshedModel m = mapping_test::horseshoe(1.2);
  const TriangleMesh mesh{m.surfels.positions, m.triangles};
  const std::vector<Vec3> d =
      hierarchical_directions(m.surfels.positions, m.surfels.normals, centroid(m.surfels.positions));
  EXPECT_EQ(measure_mesh_quality(mesh, m.surfels.normals, as_stored(d)).flipped, 0u);
}

// The Tutte embedding crowds each finger into about exp(-16) of the sphere: one-to-one in
// double, not as stored. This map gives the fingers their share.
TEST(HierarchicalEmbedding, FingersStayOneToOneAsStored) {
  const mapping_test::MeshedModel m = mapping_test::fingered_ball();
  const TriangleMesh mesh{m.surfels.positions, m.triangles};
  const std::vector<Vec3>& positions = m.surfels.positions;
  const std::vector<Vec3>& normals = m.surfels.normals;
  const std::vector<Vec3> tutte = as_stored(tutte_directions(positions, normals, Vec3(0.0)));
  EXPECT_GT(measure_quality(positions, normals, tutte).coincident, 50u);
  const std::vector<Vec3> d = hierarchical_directions(positions, normals, Vec3(0.0));
  EXPECT_EQ(measure_mesh_quality(mesh, normals, d).flipped, 0u);
  const std::vector<Vec3> stored = as_stored(d);
  const QualityReport q = measure_quality(positions, normals, stored, &mesh);
  EXPECT_EQ(q.coincident, 0u);
  ASSERT_TRUE(q.mesh.has_value());
  EXPECT_EQ(q.mesh->flipped, 0u);
  EXPECT_EQ(q.mesh->collapsed, 0u);
  // The fingers' tips (the apexes, at x = +-2.6) stay apart from the rows next to them.
  EXPECT_GT(angle_between(stored.front(), stored[1]), 1e-4);
  EXPECT_GT(angle_between(stored.back(), stored[stored.size() - 2]), 1e-4);
}

TEST(HierarchicalEmbedding, CamelIsOneToOneAsStored) {
  const std::string xyzn = mapping_test::test_model("camel.xyzn");
  if (!std::filesystem::exists(xyzn)) FAIL() << "bundled test model missing: " << xyzn;
  const SurfelCloud m = read_xyzn(xyzn);
  const TriangleMesh mesh = read_off(mapping_test::test_model("camel.off"));
  const std::vector<Vec3> stored = as_stored(hierarchical_directions(m.positions, m.normals, centroid(m.positions)));
  const QualityReport q = measure_quality(m.positions, m.normals, stored, &mesh);
  EXPECT_EQ(q.coincident, 0u); // the Tutte embedding's: 2694
  ASSERT_TRUE(q.mesh.has_value());
  EXPECT_EQ(q.mesh->collapsed, 0u); // 5318
  EXPECT_LT(q.mesh->flipped, 50u);  // 36 (the Tutte embedding's: 16), slivers of the mesh that are not the graph's
}

TEST(HierarchicalEmbedding, BadInputAndCancellation) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(500);
  const std::vector<Vec3> fewer(m.positions.begin(), m.positions.end() - 1);
  EXPECT_THROW((void)hierarchical_directions(fewer, m.normals, Vec3(0.0)), levelset::Error);
  const std::vector<Vec3> three(m.positions.begin(), m.positions.begin() + 3);
  EXPECT_THROW(
      (void)hierarchical_directions(three, std::vector<Vec3>(m.normals.begin(), m.normals.begin() + 3), Vec3(0.0)),
      levelset::Error);
  struct Cancel : Interrupter {
    bool was_interrupted(double) override { return true; }
  } cancel;
  EXPECT_THROW((void)hierarchical_directions(m.positions, m.normals, Vec3(0.0), &cancel), Cancelled);
}

// The Gauss map folds the fingered ball at its necks, the Tutte embedding puts surfels on one
// direction as stored, and the pipeline keeps this map.
TEST(HierarchicalEmbedding, PipelineKeepsItWhereTheTutteEmbeddingCrowds) {
  const mapping_test::MeshedModel m = mapping_test::fingered_ball();
  PipelineOptions o;
  o.first = FirstEvolution::None;
  o.sphere.projection = SphereProjection::Normal;
  o.repair_folds = false;
  o.fallbacks = {SphereProjection::Tutte, SphereProjection::Hierarchical};
  const ModelParameterization r = parameterize_model(m.surfels, o);
  ASSERT_EQ(r.fallbacks.size(), 2u);
  EXPECT_EQ(r.fallbacks[0].projection, SphereProjection::Tutte);
  EXPECT_GT(r.fallbacks[0].coincident, 50u);
  EXPECT_FALSE(r.fallbacks[0].kept);
  EXPECT_EQ(r.fallbacks[1].projection, SphereProjection::Hierarchical);
  EXPECT_EQ(r.fallbacks[1].folded, 0u);
  EXPECT_EQ(r.fallbacks[1].coincident, 0u);
  EXPECT_TRUE(r.fallbacks[1].kept);
  EXPECT_EQ(r.param.projection, SphereProjection::Hierarchical);
  ASSERT_TRUE(r.hierarchical.has_value());
  EXPECT_EQ(r.hierarchical->collapses, m.surfels.size() - 4);
  const TriangleMesh mesh{m.surfels.positions, m.triangles};
  EXPECT_EQ(measure_mesh_quality(mesh, m.surfels.normals, as_stored(r.param.directions)).flipped, 0u);
}
