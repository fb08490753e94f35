#include "assimp_mesh.h"

#include "levelset/base/error.h"

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <exception>
#include <map>
#include <new>

namespace levelset::surfels {

AssimpMesh read_assimp_mesh(std::string_view bytes, const std::string& ext, const std::string& name) {
  Assimp::Importer importer;
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0, ext.empty() ? "" : ext.c_str() + 1);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) { // what Assimp's readers let escape
    throw bad_input("cannot import: " + std::string(e.what()), {.file = name});
  }
  if (scene == nullptr || scene->mNumMeshes == 0)
    throw bad_input("cannot import: " + std::string(importer.GetErrorString()), {.file = name});
  // Assimp may duplicate vertices per face corner: merge exact duplicates, keeping the order
  // of first occurrence (which is the file's vertex order for indexed formats).
  AssimpMesh out;
  bool have_normals = true;
  std::map<std::array<double, 3>, std::size_t> index_of;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    have_normals = have_normals && mesh->HasNormals();
    std::vector<std::size_t> remap(mesh->mNumVertices);
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D& p = mesh->mVertices[i];
      const std::array<double, 3> key = {p.x, p.y, p.z};
      const auto [it, inserted] = index_of.emplace(key, out.vertices.size());
      if (inserted) {
        out.vertices.emplace_back(p.x, p.y, p.z);
        out.normals.push_back(mesh->HasNormals() ? Vec3(mesh->mNormals[i].x, mesh->mNormals[i].y, mesh->mNormals[i].z)
                                                 : Vec3(0.0));
      }
      remap[i] = it->second;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= mesh->mNumVertices)
          throw bad_input("face " + std::to_string(f) + " refers to vertex " + std::to_string(face.mIndices[k]) +
                              " of " + std::to_string(mesh->mNumVertices),
                          {.file = name});
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k)
        out.triangles.push_back({remap[face.mIndices[0]], remap[face.mIndices[k]], remap[face.mIndices[k + 1]]});
    }
  }
  if (!have_normals) out.normals.clear();
  return out;
}

} // namespace levelset::surfels
