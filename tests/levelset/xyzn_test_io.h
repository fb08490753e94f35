#pragma once
// Test-only loader for the shared `models/NAME.xyzn` files (x y z nx ny nz radius [r g b]).
#include "levelset/grid_geometry.h"

#include <fstream>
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

inline std::string shared_model(const std::string& name) {
  return std::string(SURFELTEX_SHARED_DATA_DIR) + "/models/" + name + ".xyzn";
}

} // namespace levelset::testing
