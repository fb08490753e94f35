// Fold-over repair on the sphere (repair.h): the fold test finds nothing on a sphere mapped
// to itself, finds mirrored caps and the fold of a thin part seen from off-centre, and the
// repair removes every flipped triangle of the model's mesh (the mesh only measures).
#include "levelset/spheremap/parameterization.h"
#include "levelset/base/error.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/spheremap/repair.h"
#include "levelset/surfels/xyzn.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::surfelgraph;
using namespace levelset::spheremap;

namespace {

std::size_t count(const std::vector<std::uint8_t>& v) {
  std::size_t c = 0;
  for (auto x : v) c += x;
  return c;
}

using mapping_test::angle_between;

/// A closed star-shaped surface r(u) about the origin as a latitude-longitude triangle mesh
/// (poles at +-Z, counter-clockwise from outside), with area-weighted vertex normals.
struct MeshModel {
  TriangleMesh mesh;
  std::vector<Vec3> normals;
};

template <typename Radius>
MeshModel lat_long_model(int rings, int segments, Radius radius) {
  MeshModel m;
  auto vertex = [&](const Vec3& u) { m.mesh.vertices.push_back(radius(u) * u); };
  vertex({0, 0, 1});
  for (int i = 1; i < rings; ++i) {
    const double t = std::numbers::pi * double(i) / double(rings);
    for (int j = 0; j < segments; ++j) {
      const double p = 2.0 * std::numbers::pi * double(j) / double(segments);
      vertex({std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)});
    }
  }
  vertex({0, 0, -1});
  const std::size_t south = m.mesh.vertices.size() - 1;
  auto at = [&](int i, int j) { return std::size_t(1 + (i - 1) * segments + (j % segments)); };
  auto tri = [&](std::size_t a, std::size_t b, std::size_t c) {
    const Vec3 n = glm::cross(m.mesh.vertices[b] - m.mesh.vertices[a], m.mesh.vertices[c] - m.mesh.vertices[a]);
    const Vec3 centre = m.mesh.vertices[a] + m.mesh.vertices[b] + m.mesh.vertices[c];
    if (glm::dot(n, centre) >= 0) {
      m.mesh.triangles.push_back({a, b, c});
    } else {
      m.mesh.triangles.push_back({a, c, b});
    }
  };
  for (int j = 0; j < segments; ++j) {
    tri(0, at(1, j), at(1, j + 1));
    tri(south, at(rings - 1, j), at(rings - 1, j + 1));
  }
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      tri(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      tri(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  m.normals.assign(m.mesh.vertices.size(), Vec3(0.0));
  for (const auto& t : m.mesh.triangles) {
    const Vec3 n = glm::cross(m.mesh.vertices[t[1]] - m.mesh.vertices[t[0]],
                              m.mesh.vertices[t[2]] - m.mesh.vertices[t[0]]);
    for (std::size_t v : t) m.normals[v] += n;
  }
  for (Vec3& n : m.normals) n = glm::normalize(n);
  return m;
}

/// Radial projection of the vertices from c.
std::vector<Vec3> radial(const std::vector<Vec3>& points, const Vec3& c) {
  std::vector<Vec3> d;
  for (const Vec3& p : points) d.push_back(glm::normalize(p - c));
  return d;
}

} // namespace

TEST(SurfaceFans, RingsOfASphereAreClosedCounterClockwiseFans) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(2000);
  const SurfaceFans fans = build_surface_fans(m.positions, m.normals);
  ASSERT_EQ(fans.size(), m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    // A Fibonacci sphere's Delaunay rings have 5 to 7 members, all closed.
    EXPECT_GE(fans.ring_size(i), 4u) << i;
    EXPECT_LE(fans.ring_size(i), 8u) << i;
    for (std::uint32_t k = fans.offsets[i]; k < fans.offsets[i + 1]; ++k) {
      EXPECT_EQ(fans.closed[k], 1) << i;
      const std::uint32_t next = fans.offsets[i] + (k + 1 - fans.offsets[i]) % std::uint32_t(fans.ring_size(i));
      const Vec3 a = m.positions[fans.members[k]] - m.positions[i];
      const Vec3 b = m.positions[fans.members[next]] - m.positions[i];
      EXPECT_GT(glm::dot(glm::cross(a, b), m.normals[i]), 0.0) << "ring of " << i << " not counter-clockwise";
    }
  }
}

TEST(SurfaceFans, ConsensusTrianglesOfASphereTriangulateItOutwards) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(2000);
  const SurfaceFans fans = build_surface_fans(m.positions, m.normals);
  // A closed triangulation of n points has 2n - 4 triangles; the consensus set differs only
  // at near-cocircular quadruples, where the fans pick different diagonals (neither or both
  // get two votes).
  const double full = 2.0 * double(m.size()) - 4.0;
  EXPECT_GT(double(fans.consensus.size()), 0.97 * full);
  EXPECT_LT(double(fans.consensus.size()), 1.03 * full);
  std::vector<int> uses(m.size(), 0);
  for (const auto& t : fans.consensus) {
    const Vec3 face = glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
    EXPECT_GT(glm::dot(face, m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]), 0.0) << "inward triangle";
    EXPECT_LT(t[0], std::min(t[1], t[2])) << "not in canonical rotation";
    for (std::uint32_t v : t) ++uses[v];
  }
  for (std::size_t i = 0; i < m.size(); ++i) EXPECT_GE(uses[i], 3) << i;
  // The identity map folds none of them.
  EXPECT_EQ(count(find_folds(fans, m.positions)), 0u);
}

TEST(FoldRepair, SphereMappedToItselfHasNoFoldsAndIsLeftBitForBit) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(3000);
  std::vector<Vec3> d = m.positions; // unit sphere about the origin: the identity
  const std::vector<Vec3> before = d;
  const RepairStats s = repair_foldovers(build_surface_fans(m.positions, m.normals), d);
  EXPECT_EQ(s.folded_before, 0u);
  EXPECT_EQ(s.folded_after, 0u);
  EXPECT_EQ(s.moved, 0u);
  EXPECT_EQ(d, before);
}

// Done-when: the sphere still maps to itself within 1e-3 rad, through the whole pipeline
// with the repair on.
TEST(FoldRepair, SharedSphereThroughThePipelineMapsToItself) {
  const SurfelCloud m = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  PipelineOptions o;
  o.sphere.center = Vec3(0.0);
  const ModelParameterization r = parameterize_model(m, o);
  EXPECT_EQ(r.repair.moved, 0u);
  double worst = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i)
    worst = std::max(worst, angle_between(r.param.directions[i], m.positions[i]));
  EXPECT_LT(worst, 1e-3);
  const TriangleMesh mesh = read_off(mapping_test::test_model("sphere.off"));
  EXPECT_EQ(measure_mesh_quality(mesh, m.normals, r.param.directions).flipped, 0u);
}

// bunny_coarse never becomes star-shaped (its ears are held by the topology constraint); run
// to max_steps its tracked surfels cross (1,887 of 3,674 triangles flipped). The chunked run
// keeps the state whose projection folds least and stops when that no longer improves.
TEST(FoldRepair, FirstEvolutionKeepsTheLeastFoldedStateOfAThinPartModel) {
  const SurfelCloud m = read_xyzn(mapping_test::test_model("bunny_coarse.xyzn"));
  PipelineOptions o;
  o.resolution = 64;
  // The tracked surfels stay on the surface since the tracker reseats lost ones, and the flow
  // then reaches a star-shaped state at step 120; before it, the fold patience decides.
  o.max_steps = 110;
  o.fold_patience = 3;
  o.fallbacks.clear(); // the flow's own result is under test (the Tutte fallback is kept here)
  const ModelParameterization r = parameterize_model(m, o);
  EXPECT_FALSE(r.evolution.stop_reached);
  EXPECT_LT(r.evolution.steps_run, o.max_steps); // stopped by the fold patience
  EXPECT_LE(r.evolution.steps, r.evolution.steps_run - o.fold_patience * o.check_every);
  EXPECT_EQ(r.repair.folded_before, r.evolution.folded_kept);
  const TriangleMesh mesh = read_off(mapping_test::test_model("bunny_coarse.off"));
  const std::size_t flipped = measure_mesh_quality(mesh, m.normals, r.param.directions).flipped;
  EXPECT_LT(double(flipped), 0.01 * double(mesh.triangles.size()));
}

TEST(FoldRepair, MirroredCapIsFoundAndUnfolded) {
  const SurfelCloud m = read_xyzn(mapping_test::test_model("sphere.xyzn"));
  const TriangleMesh mesh = read_off(mapping_test::test_model("sphere.off"));
  std::vector<Vec3> d = radial(m.positions, Vec3(0.0));
  // Mirror a cap of 0.6 rad across a plane through its axis: orientation reversed inside.
  const Vec3 axis = glm::normalize(Vec3(1, 0.2, 0.1));
  const Vec3 plane_normal = glm::normalize(glm::cross(axis, Vec3(0, 0, 1)));
  std::size_t in_cap = 0;
  for (Vec3& v : d)
    if (angle_between(v, axis) < 0.6) {
      v -= 2.0 * glm::dot(v, plane_normal) * plane_normal; // reflect about the plane through the axis and +Z
      ++in_cap;
    }
  ASSERT_GT(in_cap, 20u);
  ASSERT_GT(measure_mesh_quality(mesh, m.normals, d).flipped, 0u);
  const SurfaceFans fans = build_surface_fans(m.positions, m.normals);
  EXPECT_GT(count(find_folds(fans, d)), 0u);

  const RepairStats s = repair_foldovers(fans, d);
  EXPECT_GT(s.folded_before, 0u);
  EXPECT_EQ(s.folded_after, 0u);
  EXPECT_GT(s.moved, 0u);
  EXPECT_EQ(count(find_folds(fans, d)), 0u);
  EXPECT_EQ(measure_mesh_quality(mesh, m.normals, d).flipped, 0u);
  // The far side of the sphere is not touched.
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (angle_between(m.positions[i], axis) > 1.8) {
      EXPECT_EQ(d[i], glm::normalize(m.positions[i])) << i;
    }
  }
}

// A fold larger than a local region may be (a third of the model): the polar angle is
// remapped by theta + 1.2 sin(2 theta), which runs backwards in a band around the equator
// (the map keeps degree 1, so it can be unfolded). Only the global stage unfolds it.
TEST(FoldRepair, WideFoldedBandIsUnfoldedByTheGlobalStage) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(1500);
  std::vector<Vec3> d;
  for (const Vec3& p : m.positions) {
    const double theta = std::acos(std::clamp(p.z, -1.0, 1.0)), phi = std::atan2(p.y, p.x);
    const double t = theta + 1.2 * std::sin(2.0 * theta);
    d.emplace_back(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
  }
  const SurfaceFans fans = build_surface_fans(m.positions, m.normals);
  const std::size_t folded_before = count(find_folds(fans, d));
  ASSERT_GT(folded_before, 50u);

  RepairOptions local_only;
  local_only.global_sweeps = 0;
  std::vector<Vec3> local = d;
  const RepairStats l = repair_foldovers(fans, local, local_only);
  EXPECT_EQ(l.global_sweeps, 0);

  const RepairStats s = repair_foldovers(fans, d);
  EXPECT_GT(s.global_sweeps, 0);
  EXPECT_FALSE(s.budget_spent);
  EXPECT_LT(s.folded_after, l.folded_after);
  EXPECT_EQ(s.folded_after, count(find_folds(fans, d)));
  EXPECT_LT(double(s.folded_after), 0.1 * double(folded_before));
  for (const Vec3& v : d) EXPECT_NEAR(glm::length(v), 1.0, 1e-12);
}

// A thin part: a sphere with a long narrow spike, projected radially from a centre off the
// spike's axis. The side of the spike that faces away from the centre folds over on the
// sphere; the repair unfolds it using the surfels only.
TEST(FoldRepair, ThinSpikeSeenOffCentreIsUnfolded) {
  const Vec3 spike_axis(1, 0, 0);
  // Spike of height 1.6 and base radius ~0.25 rad, sampled finely enough to resolve its tip.
  const MeshModel model = lat_long_model(64, 128, [&](const Vec3& u) {
    return 1.0 + 1.6 * std::exp(-(1.0 - glm::dot(u, spike_axis)) / 0.03);
  });
  const std::vector<Vec3>& p = model.mesh.vertices;
  std::vector<Vec3> d = radial(p, Vec3(0.0, 0.55, 0.0));
  const std::size_t flipped_before = measure_mesh_quality(model.mesh, model.normals, d).flipped;
  ASSERT_GT(flipped_before, 0u);

  const RepairStats s = repair_foldovers(build_surface_fans(p, model.normals), d);
  EXPECT_GT(s.folded_before, 0u);
  EXPECT_EQ(s.folded_after, 0u);
  EXPECT_FALSE(s.budget_spent);
  const MeshQuality q = measure_mesh_quality(model.mesh, model.normals, d);
  EXPECT_EQ(q.flipped, 0u) << "of " << flipped_before << " flipped before";
  for (const Vec3& v : d) EXPECT_NEAR(glm::length(v), 1.0, 1e-12);
}

TEST(FoldRepair, RejectsMismatchedSizes) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(50);
  std::vector<Vec3> d(49, Vec3(0, 0, 1));
  EXPECT_THROW((void)repair_foldovers(build_surface_fans(m.positions, m.normals), d), levelset::Error);
  std::vector<Vec3> short_normals(m.normals.begin(), m.normals.end() - 1);
  EXPECT_THROW((void)build_surface_fans(m.positions, short_normals), levelset::Error);
  const SurfaceFans fans = build_surface_fans(m.positions, m.normals);
  EXPECT_THROW((void)find_folds(fans, d), levelset::Error);
}

TEST(FoldRepair, InvalidDirectionsCountAsFoldedAndAreRepaired) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(1500);
  std::vector<Vec3> d = m.positions;
  d[100] = Vec3(std::nan(""), 0.0, 0.0);
  d[700] = Vec3(0.0);
  const SurfaceFans fans = build_surface_fans(m.positions, m.normals);
  const auto folded = find_folds(fans, d);
  EXPECT_EQ(folded[100], 1);
  EXPECT_EQ(folded[700], 1);
  const RepairStats s = repair_foldovers(fans, d);
  EXPECT_EQ(s.folded_after, 0u);
  EXPECT_LT(angle_between(d[100], m.positions[100]), 0.1);
  EXPECT_LT(angle_between(d[700], m.positions[700]), 0.1);
}

// Triangles a conformal-like map crowds into 1e-11 rad (camel's legs under the Tutte
// embedding) keep their orientation in the fold test, and so do those of the mesh measure:
// written as a triple product a . (b x c), the sign is rounding at that size.
TEST(FoldRepair, CrowdedTrianglesKeepTheirOrientation) {
  constexpr std::size_t kTriangles = 500;
  SurfaceFans fans;
  std::vector<Vec3> directions, positions, normals;
  TriangleMesh mesh;
  for (std::size_t t = 0; t < kTriangles; ++t) {
    const double lat = 1.3 * std::sin(0.37 * double(t)), lon = 0.91 * double(t);
    const Vec3 a(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
    const Vec3 e1 = glm::normalize(glm::cross(a, Vec3(0.3, 0.5, 0.8))), e2 = glm::cross(a, e1);
    const double size = 1e-11 * (1.0 + 0.5 * std::cos(double(t)));
    const auto base = std::uint32_t(directions.size());
    for (const Vec3& d : {a, glm::normalize(a + size * e1), glm::normalize(a + size * e2)}) {
      directions.push_back(d);
      positions.push_back(d);
      normals.push_back(d);
    }
    fans.consensus.push_back({base, base + 1, base + 2}); // counter-clockwise about a
    mesh.triangles.push_back({base, base + 1, base + 2});
  }
  fans.offsets.assign(directions.size() + 1, 0);
  EXPECT_EQ(count(find_folds(fans, directions)), 0u);
  mesh.vertices = positions;
  EXPECT_EQ(measure_mesh_quality(mesh, normals, directions).flipped, 0u);
  for (auto& t : fans.consensus) std::swap(t[1], t[2]); // every one mirrored
  EXPECT_EQ(count(find_folds(fans, directions)), directions.size());
}
