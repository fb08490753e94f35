// Anchored patches mapped along the surface (patch_map.h): exact on flat patches, far less
// distortion on bent ones, straight rows and round stamps, seams and poles, fallbacks.
#include "levelset/texturemap/patch_map.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "support/test_models.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace levelset;
using namespace levelset::surfels;
using namespace levelset::spheremap;
using namespace levelset::texturemap;

namespace {

constexpr double kPi = std::numbers::pi;

Parameterization radial(const SurfelCloud& m) {
  ParameterizationOptions o;
  o.center = Vec3(0.0);
  return parameterize({m.positions, m.normals}, o);
}

std::size_t nearest(const SurfelCloud& m, const Vec3& p) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (glm::length(m.positions[i] - p) < glm::length(m.positions[best] - p)) best = i;
  return best;
}

/// A closed box [-2, 2] x [-2, 2] x [-0.5, 0.5] sampled on a grid of spacing h on each face,
/// inset by h / 2 from the edges.
SurfelCloud box(double h = 0.1) {
  SurfelCloud m;
  const Vec3 half(2.0, 2.0, 0.5);
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const int na = int(std::lround(2 * half[a] / h)), nb = int(std::lround(2 * half[b] / h));
      for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j) {
          Vec3 p(0.0), n(0.0);
          p[axis] = side * half[axis];
          p[a] = -half[a] + h * (i + 0.5);
          p[b] = -half[b] + h * (j + 0.5);
          n[axis] = side;
          m.positions.push_back(p);
          m.normals.push_back(n);
        }
    }
  m.radii.assign(m.positions.size(), 0.7 * h);
  return m;
}

/// A capsule about the z axis: a cylinder of radius 1 from z = -length to length, closed by
/// two half spheres, about `segments` surfels round.
SurfelCloud capsule(double length = 2.0, int segments = 64) {
  const double h = 2.0 * kPi / segments;
  std::vector<mapping_test::ProfileRow> rows;
  const int cap_rows = int(std::lround(0.5 * kPi / h));
  for (int k = 1; k < cap_rows; ++k) {
    const double a = 0.5 * kPi * k / cap_rows;
    rows.push_back({std::sin(a), length + std::cos(a), std::sin(a), std::cos(a)});
  }
  const int body_rows = int(std::lround(2.0 * length / h));
  for (int k = 0; k <= body_rows; ++k) rows.push_back({1.0, length - 2.0 * length * k / body_rows, 1.0, 0.0});
  for (int k = cap_rows - 1; k >= 1; --k) {
    const double a = 0.5 * kPi * k / cap_rows;
    rows.push_back({std::sin(a), -length - std::cos(a), std::sin(a), -std::cos(a)});
  }
  return mapping_test::revolution_surface(rows, segments, length + 1.0, -length - 1.0).surfels;
}

/// The cylinder unrolled: (arc length round the axis from phi = 0, z).
Vec2 unrolled(const Vec3& p) { return {std::atan2(p.y, p.x), p.z}; }

struct Mapped {
  SurfelMapping mapping;
  std::vector<PatchReport> reports;
};

Mapped map_patch(const SurfelCloud& m, const Parameterization& p, const std::vector<ResolvedAnchor>& anchors,
                 PatchMap mode) {
  Mapped out;
  out.mapping = map_coordinates(p, anchors, &m.positions);
  PatchMapOptions o;
  o.mode = mode;
  out.reports = apply_patch_maps(m.positions, m.normals, p, anchors, o, out.mapping);
  return out;
}

/// Four anchors on the capsule's cylinder, phi in [-50, 50] degrees, z in [-0.7, 0.7] (their
/// patch's edges, great circles on the sphere, bulge to z = +-1.1 on the cylinder), with the
/// unrolled surface's coordinates turned by 30 degrees (so rows of equal v cross the rows of
/// surfels) and scaled by 1/4 as (u, v): an isometric layout.
std::vector<ResolvedAnchor> cylinder_anchors(const SurfelCloud& m) {
  std::vector<ResolvedAnchor> anchors;
  const double phi = 50.0 * kPi / 180.0;
  for (const Vec2 corner : {Vec2(-phi, -0.7), Vec2(phi, -0.7), Vec2(phi, 0.7), Vec2(-phi, 0.7)}) {
    const std::size_t s = nearest(m, Vec3(std::cos(corner.x), std::sin(corner.x), corner.y));
    const Vec2 q = unrolled(m.positions[s]);
    const double c = std::cos(kPi / 6), sn = std::sin(kPi / 6);
    anchors.push_back({s, 1, 0.25 * Vec2(c * q.x - sn * q.y, sn * q.x + c * q.y) + Vec2(0.5)});
  }
  return anchors;
}

/// The points' mean and the principal axes of their spread: variances (larger first) and the
/// unit normal of the total-least-squares line.
struct Spread {
  Vec2 mean{0.0};
  double major = 0.0, minor = 0.0;
  Vec2 normal{0.0};
};

Spread spread(const std::vector<Vec2>& points) {
  Spread s;
  for (const Vec2& q : points) s.mean += q;
  s.mean /= double(points.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const Vec2& q : points) {
    const Vec2 d = q - s.mean;
    sxx += d.x * d.x;
    sxy += d.x * d.y;
    syy += d.y * d.y;
  }
  const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
  const double root = std::sqrt(std::max(tr * tr / 4 - det, 0.0));
  s.major = tr / 2 + root;
  s.minor = tr / 2 - root;
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  s.normal = Vec2(-std::sin(angle), std::cos(angle));
  return s;
}

/// Largest distance from the total-least-squares line through the points.
double line_deviation(const std::vector<Vec2>& points) {
  const Spread s = spread(points);
  double worst = 0.0;
  for (const Vec2& q : points) worst = std::max(worst, std::abs(glm::dot(q - s.mean, s.normal)));
  return worst;
}

/// sqrt of the ratio of the principal variances of the points (1 for a round set).
double aspect(const std::vector<Vec2>& points) {
  const Spread s = spread(points);
  return std::sqrt(s.major / s.minor);
}

} // namespace

TEST(PatchMap, NamesRoundTrip) {
  for (const auto& entry : patch_map_names()) EXPECT_EQ(patch_map_from_string(to_string(entry.value)), entry.value);
  EXPECT_THROW((void)patch_map_from_string("plane"), levelset::Error);
}

// Three anchors on a flat patch reproduce the affine map of their triangle in both modes.
TEST(PatchMap, ThreeAnchorsOnAFlatPatchGiveTheAffineMapInBothModes) {
  const SurfelCloud m = box();
  const Parameterization p = radial(m);
  auto affine = [](const Vec3& x) { return Vec2(0.3 + 0.7 * x.x - 0.2 * x.y, 0.1 + 0.25 * x.x + 0.9 * x.y); };
  std::vector<ResolvedAnchor> anchors;
  for (const Vec3 corner : {Vec3(-0.5, -0.4, 0.5), Vec3(0.6, -0.3, 0.5), Vec3(0.0, 0.6, 0.5)}) {
    const std::size_t s = nearest(m, corner);
    anchors.push_back({s, 2, affine(m.positions[s])});
  }
  for (const PatchMap mode : {PatchMap::Sphere, PatchMap::Surface}) {
    const Mapped r = map_patch(m, p, anchors, mode);
    ASSERT_EQ(r.reports.size(), 1u);
    EXPECT_EQ(r.reports[0].used, mode) << r.reports[0].fallback;
    EXPECT_TRUE(r.reports[0].surface_built) << r.reports[0].fallback;
    EXPECT_GT(r.reports[0].margin, 0u);
    std::size_t inside = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (!r.mapping.anchored[i]) continue;
      ++inside;
      EXPECT_NEAR(r.mapping.uv[i].x, affine(m.positions[i]).x, 1e-9) << i;
      EXPECT_NEAR(r.mapping.uv[i].y, affine(m.positions[i]).y, 1e-9) << i;
    }
    EXPECT_GT(inside, 30u);
    EXPECT_EQ(r.reports[0].surface.inverted, 0u);
    EXPECT_EQ(r.reports[0].sphere.inverted, 0u);
  }
}

// On a bent patch the surface mode distorts angles at least 3x less than the sphere mode.
TEST(PatchMap, BentPatchSurfaceModeDistortsAnglesThreeTimesLess) {
  const SurfelCloud m = capsule();
  const Parameterization p = radial(m);
  const Mapped r = map_patch(m, p, cylinder_anchors(m), PatchMap::Surface);
  ASSERT_EQ(r.reports.size(), 1u);
  const PatchReport& report = r.reports[0];
  EXPECT_EQ(report.used, PatchMap::Surface) << report.fallback;
  EXPECT_GT(report.surface.triangles, 500u);
  EXPECT_EQ(report.surface.inverted, 0u);
  EXPECT_GT(report.sphere.angle_mean, 3.0 * report.surface.angle_mean)
      << report.sphere.angle_mean << " vs " << report.surface.angle_mean;
  EXPECT_LT(report.surface.area_mean, report.sphere.area_mean);
}

// Bricks: rows of equal v stay straight lines on the unrolled cylinder.
TEST(PatchMap, RowsOfEqualVStayStraightOnTheCylinder) {
  const SurfelCloud m = capsule();
  const Parameterization p = radial(m);
  const auto anchors = cylinder_anchors(m);
  double deviation[2] = {0.0, 0.0};
  for (const PatchMap mode : {PatchMap::Sphere, PatchMap::Surface}) {
    const Mapped r = map_patch(m, p, anchors, mode);
    for (const double v : {0.4, 0.45, 0.5, 0.55, 0.6}) {
      std::vector<Vec2> row;
      for (std::size_t i = 0; i < m.size(); ++i)
        if (r.mapping.anchored[i] && std::abs(r.mapping.uv[i].y - v) < 0.006) row.push_back(unrolled(m.positions[i]));
      ASSERT_GT(row.size(), 8u) << v;
      deviation[int(mode)] = std::max(deviation[int(mode)], line_deviation(row));
    }
  }
  // The band |v - row| < 0.006 is 0.048 wide on the surface: a straight row deviates by half of it.
  EXPECT_LT(deviation[int(PatchMap::Surface)], 0.03) << deviation[int(PatchMap::Sphere)];
  EXPECT_GT(deviation[int(PatchMap::Sphere)], 2.0 * deviation[int(PatchMap::Surface)]);
}

// A circular stamp stays circular on the cylinder: aspect within 5 %.
TEST(PatchMap, CircularStampStaysCircular) {
  const SurfelCloud m = capsule();
  const Parameterization p = radial(m);
  const Mapped r = map_patch(m, p, cylinder_anchors(m), PatchMap::Surface);
  std::vector<Vec2> disc;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (r.mapping.anchored[i] && glm::length(r.mapping.uv[i] - Vec2(0.5, 0.52)) < 0.15)
      disc.push_back(unrolled(m.positions[i]));
  ASSERT_GT(disc.size(), 80u);
  EXPECT_LT(aspect(disc), 1.05);
  const Mapped sphere = map_patch(m, p, cylinder_anchors(m), PatchMap::Sphere);
  std::vector<Vec2> sphere_disc;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (sphere.mapping.anchored[i] && glm::length(sphere.mapping.uv[i] - Vec2(0.5, 0.52)) < 0.15)
      sphere_disc.push_back(unrolled(m.positions[i]));
  EXPECT_GT(aspect(sphere_disc), aspect(disc)) << "sphere mode " << aspect(sphere_disc) << ", surface " << aspect(disc);
}

// Patches across the phi = 0 seam and round a pole work in both modes.
TEST(PatchMap, PatchesAcrossTheSeamAndRoundThePoleWorkInBothModes) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(6000);
  const Parameterization p = radial(m);
  auto at = [&](double theta_deg, double phi_deg) {
    return nearest(m, SphereFrame{}.direction({theta_deg * kPi / 180, phi_deg * kPi / 180}));
  };
  const std::vector<ResolvedAnchor> seam = {
      {at(70, -20), 1, {0, 0}}, {at(70, 20), 1, {1, 0}}, {at(110, 20), 1, {1, 1}}, {at(110, -20), 1, {0, 1}}};
  const std::vector<ResolvedAnchor> pole = {
      {at(25, 0), 3, {0.5, 0.0}}, {at(25, 120), 3, {0.0, 0.866}}, {at(25, 240), 3, {1.0, 0.866}}};
  for (const PatchMap mode : {PatchMap::Sphere, PatchMap::Surface}) {
    const Mapped r = map_patch(m, p, {seam[0], seam[1], seam[2], seam[3], pole[0], pole[1], pole[2]}, mode);
    ASSERT_EQ(r.reports.size(), 2u);
    for (const PatchReport& report : r.reports) {
      EXPECT_EQ(report.used, mode) << report.texture << ": " << report.fallback;
      EXPECT_EQ(report.surface.inverted, 0u) << report.texture;
      EXPECT_GT(report.surface.triangles, 100u) << report.texture;
      EXPECT_LT(report.continuity.inside_max, 0.2) << report.texture; // no jump inside the patch
    }
    const std::size_t centre = at(90, 0), top = at(0, 0);
    EXPECT_EQ(r.mapping.texture[centre], 1);
    EXPECT_NEAR(r.mapping.uv[centre].x, 0.5, 0.05);
    EXPECT_NEAR(r.mapping.uv[centre].y, 0.5, 0.05);
    EXPECT_EQ(r.mapping.texture[top], 3);
    EXPECT_NEAR(r.mapping.uv[top].x, 0.5, 0.03);
    EXPECT_NEAR(r.mapping.uv[top].y, 0.577, 0.03);
  }
}

// Anchors all round the sphere: the patch closes the surface, nothing to flatten.
TEST(PatchMap, PatchCoveringTheSurfaceFallsBackToTheSphereMode) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(3000);
  const Parameterization p = radial(m);
  std::vector<ResolvedAnchor> anchors;
  const Vec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (std::size_t k = 0; k < 6; ++k) anchors.push_back({nearest(m, axes[k]), 0, Vec2(0.1 * double(k), 0.5)});
  const SurfelMapping sphere = map_coordinates(p, anchors, &m.positions);
  const Mapped r = map_patch(m, p, anchors, PatchMap::Surface);
  ASSERT_EQ(r.reports.size(), 1u);
  EXPECT_EQ(r.reports[0].used, PatchMap::Sphere);
  EXPECT_FALSE(r.reports[0].surface_built);
  EXPECT_NE(r.reports[0].fallback.find("whole surface"), std::string::npos) << r.reports[0].fallback;
  EXPECT_EQ(r.mapping.uv, sphere.uv);
}

TEST(PatchMap, SameBytesAtAnyThreadCount) {
  const SurfelCloud m = capsule();
  const Parameterization p = radial(m);
  const auto anchors = cylinder_anchors(m);
  const int threads = thread_count();
  set_thread_count(1);
  const Mapped one = map_patch(m, p, anchors, PatchMap::Surface);
  set_thread_count(2);
  const Mapped two = map_patch(m, p, anchors, PatchMap::Surface);
  set_thread_count(threads);
  EXPECT_EQ(one.mapping.uv, two.mapping.uv);
  EXPECT_EQ(one.reports[0].surface.angle_mean, two.reports[0].surface.angle_mean);
}

TEST(PatchMap, AnchorFileNamesEachTexturesPatchMap) {
  const AnchorSet set = parse_anchors(R"({"version": 1, "anchors": [], "patch_map": {"1": "surface", "2": "sphere"}})");
  ASSERT_EQ(set.patch_maps.size(), 2u);
  EXPECT_EQ(set.patch_maps.at(1), PatchMap::Surface);
  EXPECT_EQ(set.patch_maps.at(2), PatchMap::Sphere);
  EXPECT_EQ(parse_anchors(anchors_to_json(set)).patch_maps, set.patch_maps);
  EXPECT_THROW((void)parse_anchors(R"({"anchors": [], "patch_map": {"1": "plane"}})"), levelset::Error);
  EXPECT_THROW((void)parse_anchors(R"({"anchors": [], "patch_map": {"9": "sphere"}})"), levelset::Error);
  EXPECT_THROW((void)parse_anchors(R"({"anchors": [], "patch_map": ["sphere"]})"), levelset::Error);
}
// The capsule's cylinder is developable and its mesh of offset rows unrolls exactly: given the
// isometric layout at four anchors, the surface mode gives it at every surfel of the patch.
TEST(PatchMap, DevelopablePatchUnrollsToTheIsometricLayout) {
  const SurfelCloud m = capsule();
  const Parameterization p = radial(m);
  const Mapped r = map_patch(m, p, cylinder_anchors(m), PatchMap::Surface);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (!r.mapping.anchored[i]) continue;
    ++inside;
    const Vec2 q = unrolled(m.positions[i]);
    const double c = std::cos(kPi / 6), sn = std::sin(kPi / 6);
    const Vec2 isometric = 0.25 * Vec2(c * q.x - sn * q.y, sn * q.x + c * q.y) + Vec2(0.5);
    EXPECT_LT(glm::length(r.mapping.uv[i] - isometric), 1e-9) << i;
  }
  EXPECT_GT(inside, 300u);
  EXPECT_GT(r.reports[0].margin, 100u);
}
