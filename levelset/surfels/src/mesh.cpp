#include "levelset/surfels/mesh.h"

#include "levelset/base/error.h"
#include "levelset/surfels/file_gate.h"

#include <cstdint>
#include <sstream>
#include <string>

namespace levelset::surfels {

TriangleMesh read_off(const std::filesystem::path& path) {
  const std::string name = path.string();
  const std::string text = read_input_file(path);
  std::istringstream in(text);
  TriangleMesh mesh;
  std::string line;
  std::size_t line_no = 0;
  auto next_line = [&](std::istringstream& ss) {
    while (std::getline(in, line)) {
      ++line_no;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      ss.clear();
      ss.str(line);
      return true;
    }
    return false;
  };
  auto fail = [&](const std::string& what) { throw bad_input(what, {.file = name, .line = line_no}); };
  std::istringstream ss;
  if (!next_line(ss)) fail("empty file, expected OFF");
  std::string magic;
  ss >> magic;
  if (magic != "OFF") fail("expected 'OFF', found '" + magic + "'");
  long long nv = -1, nf = -1, ne = 0;
  if (!(ss >> nv)) {
    if (!next_line(ss)) fail("missing vertex/face counts");
    ss >> nv;
  }
  if (!(ss >> nf >> ne) || nv < 0 || nf < 0) fail("bad vertex/face counts");
  // Every vertex line takes at least 6 bytes ("0 0 0" and a line break), every face line 8
  // ("3 0 1 2" and a line break): counts the file cannot hold are refused before allocating.
  const auto needed = double(nv) * 6.0 + double(nf) * 8.0;
  if (needed > double(text.size()) + 1.0)
    fail(std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces need at least " +
         std::to_string(std::uint64_t(needed)) + " bytes, the file has " + std::to_string(text.size()));
  mesh.vertices.reserve(std::size_t(nv));
  for (long long i = 0; i < nv; ++i) {
    if (!next_line(ss)) fail("file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    Vec3 p;
    if (!(ss >> p.x >> p.y >> p.z)) fail("expected 3 vertex coordinates");
    mesh.vertices.push_back(p);
  }
  mesh.triangles.reserve(std::size_t(nf));
  for (long long f = 0; f < nf; ++f) {
    if (!next_line(ss)) fail("file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    long long k = 0;
    if (!(ss >> k) || k < 3) fail("face with fewer than 3 vertices");
    std::vector<std::size_t> idx;
    for (long long j = 0; j < k; ++j) {
      long long v = -1;
      if (!(ss >> v) || v < 0 || v >= nv) fail("face vertex index missing or out of range");
      idx.push_back(std::size_t(v));
    }
    for (std::size_t j = 1; j + 1 < idx.size(); ++j) mesh.triangles.push_back({idx[0], idx[j], idx[j + 1]});
  }
  return mesh;
}

} // namespace levelset::surfels
