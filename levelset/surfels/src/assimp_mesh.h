#pragma once
// Meshes through Assimp, from bytes in memory: the vertices (corners merged), their normals
// if every mesh of the file has them, and the faces as triangle fans.

#include "levelset/base/vec.h"

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace levelset::surfels {

using Triangles = std::vector<std::array<std::size_t, 3>>;

struct AssimpMesh {
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals; ///< empty unless the file has a normal for every vertex
  Triangles triangles;
};

/// Assimp reads `bytes` as a file of extension `ext` (".ply", ".obj", ...) with no
/// post-processing (Assimp's own steps abort on some malformed files); the faces are split
/// into fans here, every index checked.
/// @throw Error (BadInput, naming `name`) if Assimp cannot read it, it has no mesh, or a
/// face refers to a vertex that does not exist
[[nodiscard]] AssimpMesh read_assimp_mesh(std::string_view bytes, const std::string& ext, const std::string& name);

} // namespace levelset::surfels
