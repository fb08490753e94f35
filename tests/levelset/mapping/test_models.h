#pragma once
// Shared helpers of the mapping tests: synthetic surfels and the shared models.
#include "levelset/mapping/surfel_model.h"

#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace mapping_test {

inline std::string shared_model(const std::string& name) {
  return std::string(SURFELTEX_SHARED_DATA_DIR) + "/models/" + name;
}

/// Fibonacci sphere of n surfels with radius r about c (outward normals).
inline levelset::mapping::SurfelModel fibonacci_sphere(std::size_t n, double r = 1.0,
                                                       levelset::Vec3 c = levelset::Vec3(0.0)) {
  levelset::mapping::SurfelModel m;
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
  levelset::mapping::SurfelModel surfels;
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
  m.surfels.radii = levelset::mapping::estimate_radii(m.surfels.positions);
  return m;
}

} // namespace mapping_test
