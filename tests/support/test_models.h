#pragma once
// Helpers of the mapping tests: synthetic surfels and the bundled test models.
#include "levelset/surfels/cloud.h"

#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace mapping_test {

/// The angle between two directions (radians), accurate near 0 and pi.
inline double angle_between(const levelset::Vec3& a, const levelset::Vec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

inline std::string test_model(const std::string& name) {
  return std::string(SURFELTEX_TEST_DATA_DIR) + "/models/" + name;
}

/// Fibonacci sphere of n surfels with radius r about c (outward normals).
inline levelset::surfels::SurfelCloud fibonacci_sphere(std::size_t n, double r = 1.0,
                                                       levelset::Vec3 c = levelset::Vec3(0.0)) {
  levelset::surfels::SurfelCloud m;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n);
    const double s = std::sqrt(1.0 - z * z);
    const levelset::Vec3 d(s * std::cos(golden * double(i)), s * std::sin(golden * double(i)), z);
    m.positions.push_back(c + r * d);
    m.normals.push_back(d);
    m.radii.push_back(r * 2.0 / std::sqrt(double(n)));
  }
  return m;
}

/// A surfel model with its triangle mesh (same vertex order).
struct MeshedModel {
  levelset::surfels::SurfelCloud surfels;
  std::vector<std::array<std::size_t, 3>> triangles; ///< counter-clockwise seen from outside
};

/// A horseshoe, not star-shaped about its centroid: the ellipsoid with semi-axes (3, 0.6, 0.6)
/// bent about the z axis onto a circle of radius `bend` (the long axis becomes an arc of
/// 6 / bend radians), sampled on a latitude-longitude grid with a surfel at each pole.
inline MeshedModel horseshoe(double bend = 1.2, int rings = 80, int segments = 60) {
  auto point = [bend](double t, double p) {
    const levelset::Vec3 e(3.0 * std::cos(t), 0.6 * std::sin(t) * std::cos(p), 0.6 * std::sin(t) * std::sin(p));
    const double a = e.x / bend;
    return levelset::Vec3((bend + e.y) * std::sin(a), (bend + e.y) * std::cos(a) - bend, e.z);
  };
  MeshedModel m;
  auto add = [&](double t, double p, levelset::Vec3 normal) {
    m.surfels.positions.push_back(point(t, p));
    m.surfels.normals.push_back(glm::normalize(normal));
  };
  const double pi = std::numbers::pi, e = 1e-6;
  // At a pole the normal points from the axis just inside it (the mean of two opposite points
  // of a small ring) to the tip: one point of the ring alone gives a tangent.
  auto pole_normal = [&](double t, double inward) {
    return point(t, 0.0) - 0.5 * (point(t + inward, 0.0) + point(t + inward, pi));
  };
  add(0.0, 0.0, pole_normal(0.0, 1e-3));
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double t = pi * i / rings, p = 2.0 * pi * j / segments;
      add(t, p, glm::cross(point(t + e, p) - point(t - e, p), point(t, p + e) - point(t, p - e)));
    }
  add(pi, 0.0, pole_normal(pi, -1e-3));
  const std::size_t south = m.surfels.positions.size() - 1;
  auto id = [segments](int i, int j) { return std::size_t(1 + (i - 1) * segments + j % segments); };
  for (int j = 0; j < segments; ++j) m.triangles.push_back({0, id(1, j), id(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j) m.triangles.push_back({south, id(rings - 1, j + 1), id(rings - 1, j)});
  m.surfels.radii = levelset::surfels::estimate_radii(m.surfels.positions);
  return m;
}

/// One ring of a surface of revolution about z: radius and height of its surfels, and their
/// normal's radial and z components.
struct ProfileRow {
  double radius, z, normal_radial, normal_z;
};

/// A closed surface of revolution: an apex at each end (+z first), the rows between sampled by
/// `segments` surfels each, every row offset by half a segment from the one before, zipped into
/// triangles counter-clockwise seen from outside.
inline MeshedModel revolution_surface(const std::vector<ProfileRow>& rows, int segments, double top, double bottom) {
  const double pi = std::numbers::pi;
  MeshedModel m;
  m.surfels.positions.push_back({0.0, 0.0, top});
  m.surfels.normals.push_back({0.0, 0.0, 1.0});
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * pi * (j + 0.5 * double(r % 2)) / segments;
      const levelset::Vec3 radial(std::cos(phi), std::sin(phi), 0.0);
      m.surfels.positions.push_back(rows[r].radius * radial + levelset::Vec3(0.0, 0.0, rows[r].z));
      m.surfels.normals.push_back(
          glm::normalize(rows[r].normal_radial * radial + levelset::Vec3(0.0, 0.0, rows[r].normal_z)));
    }
  m.surfels.positions.push_back({0.0, 0.0, bottom});
  m.surfels.normals.push_back({0.0, 0.0, -1.0});
  const std::size_t last = m.surfels.positions.size() - 1;
  auto id = [segments](std::size_t r, int j) { return 1 + r * std::size_t(segments) + std::size_t(j % segments); };
  for (int j = 0; j < segments; ++j) m.triangles.push_back({0, id(0, j), id(0, j + 1)});
  // Row r + 1's surfel j lies between surfels j and j + 1 of row r (between j - 1 and j when
  // row r is the offset one).
  for (std::size_t r = 0; r + 1 < rows.size(); ++r)
    for (int j = 0; j < segments; ++j) {
      if (r % 2 == 0) {
        m.triangles.push_back({id(r, j), id(r + 1, j), id(r, j + 1)});
        m.triangles.push_back({id(r + 1, j), id(r + 1, j + 1), id(r, j + 1)});
      } else {
        m.triangles.push_back({id(r, j), id(r + 1, j + 1), id(r, j + 1)});
        m.triangles.push_back({id(r, j), id(r + 1, j), id(r + 1, j + 1)});
      }
    }
  for (int j = 0; j < segments; ++j) m.triangles.push_back({last, id(rows.size() - 1, j + 1), id(rows.size() - 1, j)});
  m.surfels.radii = levelset::surfels::estimate_radii(m.surfels.positions);
  return m;
}

/// A ball of radius 1 with a finger of radius 0.1 and length 1.6 on each side, along the x
/// axis (a surface of revolution, 1378 surfels). A conformal map crowds each finger's tip into
/// about exp(-16) of the sphere, and so does the Tutte embedding: below the precision of
/// float angles away from the poles.
inline MeshedModel fingered_ball() {
  constexpr double finger = 0.1, length = 1.6, dz = 0.06;
  auto radius = [](double z) { return finger + (1.0 - finger) * std::exp(-std::pow(z / 0.9, 6.0)); };
  const double top = 1.0 + length;
  std::vector<ProfileRow> rows;
  for (double z = top - dz; z > -top + dz / 2.0; z -= dz) {
    const double h = 1e-5, slope = (radius(z + h) - radius(z - h)) / (2.0 * h);
    const double l = std::hypot(1.0, slope);
    rows.push_back({radius(z), z, 1.0 / l, -slope / l});
  }
  MeshedModel m = revolution_surface(rows, 16, top, -top);
  for (auto* points : {&m.surfels.positions, &m.surfels.normals})
    for (levelset::Vec3& p : *points) p = levelset::Vec3(p.z, p.x, p.y); // the axis along x
  return m;
}

/// A double cone (rim of radius 1 at z = 0, apexes at z = +-1: a 90 degree ridge), with the
/// rows nearest the rim `rim_gap` from it along the slant. The mesh's triangles along the rim
/// are obtuse (a long rim edge over a near row); the shortest edges near the rim cross it
/// (from the upper near row to the lower), not along it.
inline MeshedModel ridged_bicone(int segments = 24, double rim_gap = 0.08) {
  std::vector<double> heights{0.9, 0.75, 0.6, 0.45, 0.3, 0.15, rim_gap / std::sqrt(2.0)}; // of the upper rows
  std::vector<ProfileRow> rows;
  for (double z : heights) rows.push_back({1.0 - z, z, 1.0, 1.0});
  rows.push_back({1.0, 0.0, 1.0, 0.0});
  for (auto it = heights.rbegin(); it != heights.rend(); ++it) rows.push_back({1.0 - *it, -*it, 1.0, -1.0});
  return revolution_surface(rows, segments, 1.0, -1.0);
}

/// The ellipsoid with semi-axes (1, 1, thickness), `rows` rows from pole to pole: a disc whose
/// rim is much sharper than its sampling.
inline MeshedModel thin_disc(double thickness = 0.01, int rows = 40, int segments = 40) {
  const double pi = std::numbers::pi;
  std::vector<ProfileRow> profile;
  for (int i = 1; i < rows; ++i) {
    const double theta = pi * i / rows;
    profile.push_back({std::sin(theta), thickness * std::cos(theta), std::sin(theta), std::cos(theta) / thickness});
  }
  return revolution_surface(profile, segments, thickness, -thickness);
}

} // namespace mapping_test
