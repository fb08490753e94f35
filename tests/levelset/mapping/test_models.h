#pragma once
// Shared helpers of the mapping tests: synthetic surfels and the shared models.
#include "levelset/mapping/surfel_model.h"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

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

} // namespace mapping_test
