#pragma once
// Test-only surfel inputs: the bundled `models/NAME.xyzn` files and a sampled sphere.
#include "levelset/surfels/xyzn.h"

#include <cmath>
#include <numbers>
#include <string>

namespace levelset::testing {

/// Positions, normals, radii (and colours) of a model.
using XyznModel = surfels::SurfelCloud;

/// A bundled model, through the library's one xyzn reader.
inline XyznModel load_xyzn(const std::string& path) { return surfels::read_xyzn(path); }

/// Fibonacci sphere: n near-uniform surfels on the sphere of radius R about c, outward
/// normals, radius 1.4 x the mean spacing (overlapping splats, like the shared models).
inline XyznModel fibonacci_sphere(std::size_t n, double R, const Vec3& c = Vec3(0.0)) {
  XyznModel s;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double spacing = std::sqrt(4.0 * std::numbers::pi / double(n)) * R;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n);
    const double r = std::sqrt(1.0 - z * z);
    const Vec3 dir(r * std::cos(golden * double(i)), r * std::sin(golden * double(i)), z);
    s.positions.push_back(c + R * dir);
    s.normals.push_back(dir);
    s.radii.push_back(1.4 * spacing);
  }
  return s;
}

inline std::string test_model(const std::string& name) {
  return std::string(SURFELTEX_TEST_DATA_DIR) + "/models/" + name + ".xyzn";
}

} // namespace levelset::testing
