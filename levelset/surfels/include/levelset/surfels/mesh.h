#pragma once
/// @file mesh.h
/// @brief A triangle mesh over the surfels (vertex i = surfel i), read from ASCII OFF: what
/// the quality measures compare a parameterization against.

#include "levelset/base/vec.h"

#include <array>
#include <cstddef>
#include <filesystem>
#include <vector>

namespace levelset::surfels {

/// Vertex positions and counter-clockwise (seen from outside) triangles.
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::size_t, 3>> triangles;
};

/// Reads an ASCII OFF file (polygons are fan-triangulated).
/// @throw Error (BadInput, with the file and line) on malformed input
[[nodiscard]] TriangleMesh read_off(const std::filesystem::path& path);

} // namespace levelset::surfels
