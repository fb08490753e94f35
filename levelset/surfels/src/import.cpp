#include "levelset/surfels/import.h"

#include "levelset/base/error.h"
#include "levelset/surfels/file_gate.h"
#include "levelset/surfels/mesh.h"
#include "levelset/surfels/neighbor_query.h"
#include "levelset/surfels/xyzn.h"
#include "assimp_mesh.h"
#include "ply_counts.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <new>
#include <queue>
#include <string>
#include <tuple>

namespace levelset::surfels {
namespace {

/// Area-weighted vertex normals (sum of un-normalised face cross products).
std::vector<Vec3> area_weighted_normals(const std::vector<Vec3>& v, const Triangles& triangles) {
  std::vector<Vec3> n(v.size(), Vec3(0.0));
  for (const auto& t : triangles) {
    const Vec3 c = glm::cross(v[t[1]] - v[t[0]], v[t[2]] - v[t[0]]);
    for (std::size_t k : t) n[k] += c;
  }
  return n;
}

/// Unit normal of the plane through the neighbours (smallest eigenvector of their covariance,
/// by power iteration on trace I - covariance), of either sign.
Vec3 plane_normal(std::span<const Vec3> points, const std::vector<Neighbor>& neighbours, const Vec3& start) {
  Vec3 mean(0.0);
  for (const Neighbor& nb : neighbours) mean += points[nb.index];
  mean /= double(std::max<std::size_t>(neighbours.size(), 1));
  double cov[3][3] = {};
  for (const Neighbor& nb : neighbours) {
    const Vec3 d = points[nb.index] - mean;
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) cov[r][s] += d[r] * d[s];
  }
  const double trace = cov[0][0] + cov[1][1] + cov[2][2];
  Vec3 x = glm::normalize(start + Vec3(1e-9, 2e-9, 3e-9));
  for (int iteration = 0; iteration < 60; ++iteration) {
    Vec3 y;
    for (int r = 0; r < 3; ++r) y[r] = trace * x[r] - (cov[r][0] * x[0] + cov[r][1] * x[1] + cov[r][2] * x[2]);
    const double length = glm::length(y);
    if (!(length > 0.0)) break;
    x = y / length;
  }
  return x;
}

SurfelCloud finish(std::vector<Vec3> vertices, std::vector<Vec3> normals, const Triangles& triangles,
                   const std::string& name) {
  if (vertices.empty()) throw bad_input("no vertices", {.file = name});
  if (normals.size() != vertices.size())
    normals = triangles.empty() ? estimate_normals(vertices) : area_weighted_normals(vertices, triangles);
  SurfelCloud cloud;
  cloud.positions = std::move(vertices);
  cloud.normals.reserve(normals.size());
  for (const Vec3& n : normals) {
    const double length = glm::length(n);
    cloud.normals.push_back(length > 0.0 ? n / length : Vec3(0, 0, 1));
  }
  complete_radii(cloud);
  return cloud;
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return ext;
}

} // namespace

std::vector<Vec3> estimate_normals(std::span<const Vec3> points, int k) {
  const std::size_t n = points.size();
  std::vector<Vec3> normals(n, Vec3(0, 0, 1));
  if (n < 3) return normals;
  const NeighborQuery tree(points);
  const std::size_t kk = std::min<std::size_t>(std::size_t(std::max(k, 3)), n);
  std::vector<std::vector<Neighbor>> neighbours(n);
  Vec3 centroid(0.0);
  for (const Vec3& p : points) centroid += p;
  centroid /= double(n);
  for (std::size_t i = 0; i < n; ++i) {
    tree.knn(points[i], kk, neighbours[i]);
    normals[i] = plane_normal(points, neighbours[i], points[i] - centroid);
  }
  // Prim's algorithm over the symmetric neighbour graph, cost 1 - |n_i . n_j|: the sign travels
  // along the neighbours whose planes agree best, so it crosses a thin part's edge last.
  std::vector<std::vector<std::size_t>> graph(n);
  for (std::size_t i = 0; i < n; ++i)
    for (const Neighbor& nb : neighbours[i])
      if (nb.index != i) {
        graph[i].push_back(nb.index);
        graph[nb.index].push_back(i);
      }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  // Seeds: farthest from the centroid first (ties by index), one per connected part.
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double da = glm::length(points[a] - centroid), db = glm::length(points[b] - centroid);
    return da != db ? da > db : a < b;
  });
  std::vector<std::uint8_t> oriented(n, 0);
  using Item = std::tuple<double, std::size_t, std::size_t>; // cost, surfel, the oriented neighbour it follows
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (const std::size_t seed : order) {
    if (oriented[seed] != 0) continue;
    if (glm::dot(normals[seed], points[seed] - centroid) < 0.0) normals[seed] = -normals[seed];
    oriented[seed] = 1;
    for (std::size_t j : graph[seed]) queue.emplace(1.0 - std::abs(glm::dot(normals[seed], normals[j])), j, seed);
    while (!queue.empty()) {
      const auto [cost, i, from] = queue.top();
      queue.pop();
      if (oriented[i] != 0) continue;
      if (glm::dot(normals[i], normals[from]) < 0.0) normals[i] = -normals[i];
      oriented[i] = 1;
      for (std::size_t j : graph[i])
        if (oriented[j] == 0) queue.emplace(1.0 - std::abs(glm::dot(normals[i], normals[j])), j, i);
    }
  }
  return normals;
}

namespace {

SurfelCloud import_any(const std::filesystem::path& path) {
  const std::string name = path.string();
  const std::string ext = lower_extension(path);
  if (ext == ".xyzn") return read_xyzn(path);
  if (ext == ".off") { // read_off keeps the file's vertex order exactly
    const TriangleMesh mesh = read_off(path);
    return finish(mesh.vertices, {}, mesh.triangles, name);
  }
  // Read through the input gate and parsed from memory: Assimp never opens the file itself
  // (a FIFO cannot block it), and a PLY header's counts are checked against the file first.
  const std::string bytes = read_input_file(path);
  if (ext == ".ply") check_ply_counts(bytes, name);
  AssimpMesh mesh = read_assimp_mesh(bytes, ext, name);
  return finish(std::move(mesh.vertices), std::move(mesh.normals), mesh.triangles, name);
}

} // namespace

SurfelCloud import_cloud(const std::filesystem::path& path) {
  try {
    return import_any(path);
  } catch (const std::bad_alloc&) {
    throw bad_input("out of memory while importing the file", {.file = path.string()});
  }
}

} // namespace levelset::surfels
