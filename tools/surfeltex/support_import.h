#pragma once
/// @file support_import.h
/// @brief Mesh / point files -> surfels: .xyzn (ASCII x y z nx ny nz [r [r g b]]) directly,
/// .ply/.obj/.off and other Assimp formats through Assimp. Vertex order is kept (no vertex
/// joining), so vertex i of the file is surfel i. Normals: the file's, else area-weighted
/// vertex normals of the triangles, else (point clouds) PCA normals of the 12 nearest
/// neighbours oriented away from the centroid. Radii: 0.8 x distance to the 8th neighbour.

#include "levelset/mapping/surfel_model.h"

#include <string>

namespace surfeltex::cli {

/// @throw std::runtime_error naming the file
[[nodiscard]] levelset::mapping::SurfelModel import_surfels(const std::string& path);

} // namespace surfeltex::cli
