#pragma once
// Surfel samplings of surfaces that are, and are not, one closed genus-0 surface: what the
// surface check (levelset/surfelgraph/surface_check.h) must tell apart.
#include "support/test_models.h"

#include <cmath>
#include <numbers>
#include <random>

namespace surface_samples {

using levelset::Vec3;
using levelset::surfels::SurfelCloud;

inline void add(SurfelCloud& m, const Vec3& p, const Vec3& n) {
  m.positions.push_back(p);
  m.normals.push_back(n);
  m.radii.push_back(0.05);
}

/// Torus about the z axis, major radius R, tube radius r, rows of `around` surfels round the
/// tube (staggered), `along` rows.
inline SurfelCloud torus(int along = 60, int around = 40, double R = 1.0, double r = 0.4) {
  SurfelCloud m;
  for (int i = 0; i < along; ++i)
    for (int j = 0; j < around; ++j) {
      const double u = 2.0 * std::numbers::pi * (i + 0.5 * (j % 2)) / along, v = 2.0 * std::numbers::pi * j / around;
      const Vec3 radial(std::cos(u), std::sin(u), 0.0);
      const Vec3 n = std::cos(v) * radial + Vec3(0.0, 0.0, std::sin(v));
      add(m, R * radial + r * n, n);
    }
  return m;
}

inline SurfelCloud two_spheres(std::size_t each = 1000) {
  SurfelCloud m = mapping_test::fibonacci_sphere(each);
  const SurfelCloud b = mapping_test::fibonacci_sphere(each, 1.0, Vec3(3.0, 0.0, 0.0));
  m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
  m.normals.insert(m.normals.end(), b.normals.begin(), b.normals.end());
  m.radii.insert(m.radii.end(), b.radii.begin(), b.radii.end());
  return m;
}

/// The upper half (z > 0) of a Fibonacci sphere of 2 * about surfels.
inline SurfelCloud hemisphere(std::size_t about = 2000) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(2 * about);
  SurfelCloud m;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.positions[i].z > 0.0) add(m, s.positions[i], s.normals[i]);
  return m;
}

/// A flat disc of radius 1 on a square lattice, normals +z.
inline SurfelCloud disc(int across = 40) {
  SurfelCloud m;
  for (int i = 0; i < across; ++i)
    for (int j = 0; j < across; ++j) {
      const double x = 2.0 * i / across - 1.0, y = 2.0 * j / across - 1.0;
      if (x * x + y * y < 1.0) add(m, Vec3(x, y, 0.0), Vec3(0.0, 0.0, 1.0));
    }
  return m;
}

/// n surfels on a line.
inline SurfelCloud line(std::size_t n = 500) {
  SurfelCloud m;
  for (std::size_t i = 0; i < n; ++i) add(m, Vec3(0.01 * double(i), 0.0, 0.0), Vec3(0.0, 0.0, 1.0));
  return m;
}

/// The first n surfels of a unit sphere's Fibonacci sampling.
inline SurfelCloud few(std::size_t n) {
  SurfelCloud m = mapping_test::fibonacci_sphere(8);
  m.positions.resize(n), m.normals.resize(n), m.radii.resize(n);
  return m;
}

/// A Fibonacci sphere whose positions carry Gaussian noise of `sigma` surfel spacings.
inline SurfelCloud noisy_sphere(std::size_t n = 3000, double sigma = 0.3, unsigned seed = 1) {
  SurfelCloud m = mapping_test::fibonacci_sphere(n);
  const double spacing = std::sqrt(4.0 * std::numbers::pi / double(n));
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, sigma * spacing);
  for (Vec3& p : m.positions) p += Vec3(g(rng), g(rng), g(rng));
  return m;
}

/// A sphere sampled unevenly: every surfel of the upper half kept, 15 % of the lower half's.
inline SurfelCloud uneven_sphere(std::size_t n = 6000, unsigned seed = 1) {
  const SurfelCloud s = mapping_test::fibonacci_sphere(n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SurfelCloud m;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (u(rng) < (s.positions[i].z > 0.0 ? 1.0 : 0.15)) add(m, s.positions[i], s.normals[i]);
  return m;
}

} // namespace surface_samples
