#pragma once
// Test-only surfel inputs: a loader for the shared `models/NAME.xyzn` files
// (x y z nx ny nz radius [r g b]) and a sampled sphere.
#include "levelset/numerics/grid_geometry.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace levelset::testing {

struct XyznModel {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<double> radii;
};

inline XyznModel load_xyzn(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  XyznModel model;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    Vec3 p, n;
    double r = 0.0;
    if (!(fields >> p.x >> p.y >> p.z >> n.x >> n.y >> n.z >> r)) continue;
    model.positions.push_back(p);
    model.normals.push_back(n);
    model.radii.push_back(r);
  }
  return model;
}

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
