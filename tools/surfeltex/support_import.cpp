// Mesh / point files -> surfels (see support_import.h).
#include "support_import.h"

#include "levelset/mapping/quality.h"
#include "levelset/surfels/neighbor_query.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace surfeltex::cli {
namespace {

using levelset::Vec3;

/// Area-weighted vertex normals (sum of un-normalised face cross products).
std::vector<Vec3> area_weighted_normals(const std::vector<Vec3>& v, const std::vector<std::array<std::size_t, 3>>& tris) {
  std::vector<Vec3> n(v.size(), Vec3(0.0));
  for (const auto& t : tris) {
    const Vec3 c = glm::cross(v[t[1]] - v[t[0]], v[t[2]] - v[t[0]]);
    for (std::size_t k : t) n[k] += c;
  }
  return n;
}

/// PCA normals of the k nearest neighbours, oriented away from the centroid.
std::vector<Vec3> pca_normals(const std::vector<Vec3>& v) {
  const levelset::NeighborQuery tree{std::span<const Vec3>(v)};
  Vec3 c(0.0);
  for (const Vec3& p : v) c += p;
  c /= double(v.size());
  std::vector<Vec3> out(v.size());
  std::vector<levelset::Neighbor> nn;
  for (std::size_t i = 0; i < v.size(); ++i) {
    tree.knn(v[i], 12, nn);
    Vec3 mean(0.0);
    for (const auto& nb : nn) mean += v[nb.index];
    mean /= double(std::max<std::size_t>(nn.size(), 1));
    double cov[3][3] = {};
    for (const auto& nb : nn) {
      const Vec3 d = v[nb.index] - mean;
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) cov[r][s] += d[r] * d[s];
    }
    // Smallest eigenvector of cov = largest of (trace I - cov): power iteration.
    const double tr = cov[0][0] + cov[1][1] + cov[2][2];
    Vec3 x = glm::normalize(v[i] - c + Vec3(1e-9, 2e-9, 3e-9));
    for (int it = 0; it < 60; ++it) {
      Vec3 y;
      for (int r = 0; r < 3; ++r) y[r] = tr * x[r] - (cov[r][0] * x[0] + cov[r][1] * x[1] + cov[r][2] * x[2]);
      const double len = glm::length(y);
      if (!(len > 0.0)) break;
      x = y / len;
    }
    out[i] = glm::dot(x, v[i] - c) < 0.0 ? -x : x;
  }
  return out;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return ext;
}

levelset::mapping::SurfelModel finish(std::vector<Vec3> vertices, std::vector<Vec3> normals,
                                      const std::vector<std::array<std::size_t, 3>>& triangles,
                                      const std::string& path) {
  if (vertices.empty()) throw std::runtime_error(path + ": no vertices");
  if (normals.size() != vertices.size())
    normals = triangles.empty() ? pca_normals(vertices) : area_weighted_normals(vertices, triangles);
  levelset::mapping::SurfelModel m;
  m.positions = std::move(vertices);
  m.normals.reserve(normals.size());
  for (const Vec3& n : normals) {
    const double len = glm::length(n);
    m.normals.push_back(len > 0.0 ? n / len : Vec3(0, 0, 1));
  }
  m.radii = levelset::mapping::estimate_radii(m.positions);
  return m;
}

} // namespace

levelset::mapping::SurfelModel import_surfels(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".xyzn") return levelset::mapping::read_xyzn(path);
  if (ext == ".off") { // the library's reader keeps the file's vertex order exactly
    const levelset::mapping::TriangleMesh mesh = levelset::mapping::read_off(path);
    return finish(mesh.vertices, {}, mesh.triangles, path);
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
  if (scene == nullptr || scene->mNumMeshes == 0)
    throw std::runtime_error(path + ": cannot import: " + std::string(importer.GetErrorString()));
  // Assimp may duplicate vertices per face corner: merge exact duplicates, keeping the order
  // of first occurrence (which is the file's vertex order for indexed formats).
  std::vector<Vec3> vertices, normals;
  bool have_normals = true;
  std::vector<std::array<std::size_t, 3>> triangles;
  std::map<std::array<double, 3>, std::size_t> index_of;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    have_normals = have_normals && mesh->HasNormals();
    std::vector<std::size_t> remap(mesh->mNumVertices);
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D& p = mesh->mVertices[i];
      const std::array<double, 3> key = {p.x, p.y, p.z};
      const auto [it, inserted] = index_of.emplace(key, vertices.size());
      if (inserted) {
        vertices.emplace_back(p.x, p.y, p.z);
        normals.push_back(mesh->HasNormals() ? Vec3(mesh->mNormals[i].x, mesh->mNormals[i].y, mesh->mNormals[i].z)
                                             : Vec3(0.0));
      }
      remap[i] = it->second;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices == 3)
        triangles.push_back({remap[face.mIndices[0]], remap[face.mIndices[1]], remap[face.mIndices[2]]});
    }
  }
  if (!have_normals) normals.clear();
  return finish(std::move(vertices), std::move(normals), triangles, path);
}

} // namespace surfeltex::cli
