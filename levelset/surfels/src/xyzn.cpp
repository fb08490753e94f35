#include "levelset/surfels/xyzn.h"

#include "levelset/base/atomic_file.h"
#include "levelset/base/error.h"
#include "levelset/surfels/file_gate.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace levelset::surfels {

SurfelCloud parse_xyzn(std::istream& in, const std::string& name) {
  SurfelCloud cloud;
  std::string line;
  std::size_t line_no = 0, columns = 0;
  auto fail = [&](const std::string& what) { throw bad_input(what, {.file = name, .line = line_no}); };
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::vector<double> v;
    double x = 0;
    while (fields >> x) v.push_back(x);
    if (!fields.eof()) fail("not a number");
    if (v.size() != 6 && v.size() != 7 && v.size() != 10)
      fail("expected 6, 7 or 10 columns, found " + std::to_string(v.size()));
    if (columns == 0) columns = v.size();
    if (v.size() != columns)
      fail("expected " + std::to_string(columns) + " columns like the first line, found " + std::to_string(v.size()));
    for (double c : v)
      if (!std::isfinite(c)) fail("not finite");
    const Vec3 normal(v[3], v[4], v[5]);
    const double length = glm::length(normal);
    if (!(length > 0.0)) fail("zero normal");
    if (v.size() >= 7 && v[6] < 0.0) fail("negative radius");
    cloud.positions.emplace_back(v[0], v[1], v[2]);
    cloud.normals.push_back(normal / length);
    cloud.radii.push_back(v.size() >= 7 ? v[6] : 0.0);
    if (v.size() == 10) {
      for (int k = 7; k < 10; ++k)
        if (v[std::size_t(k)] < 0.0 || v[std::size_t(k)] > 255.0) fail("colour outside 0..255");
      cloud.colours.emplace_back(v[7] / 255.0, v[8] / 255.0, v[9] / 255.0);
    }
  }
  if (cloud.empty()) throw bad_input("no surfels", {.file = name});
  complete_radii(cloud);
  return cloud;
}

SurfelCloud read_xyzn(const std::filesystem::path& path) {
  std::istringstream in(read_input_file(path));
  return parse_xyzn(in, path.string());
}

void write_xyzn(const SurfelCloud& cloud, const std::filesystem::path& path) {
  cloud.validate();
  std::string text;
  char buffer[256];
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3& p = cloud.positions[i];
    const Vec3& n = cloud.normals[i];
    int length = std::snprintf(buffer, sizeof buffer, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g", p.x, p.y, p.z, n.x, n.y,
                               n.z, cloud.radii[i]);
    text.append(buffer, std::size_t(length));
    if (!cloud.colours.empty()) {
      const Vec3 c = glm::clamp(cloud.colours[i], 0.0, 1.0) * 255.0;
      length = std::snprintf(buffer, sizeof buffer, " %ld %ld %ld", std::lround(c.x), std::lround(c.y), std::lround(c.z));
      text.append(buffer, std::size_t(length));
    }
    text += '\n';
  }
  write_file_atomically(path, text);
}

} // namespace levelset::surfels
