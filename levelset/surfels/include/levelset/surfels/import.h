#pragma once
/// @file import.h
/// @brief Meshes and point files to surfels: `.xyzn` through the xyzn reader, `.off` through
/// read_off(), `.ply`, `.obj` and the other formats Assimp reads through Assimp. For `.xyzn`
/// and `.off` vertex i of the file is surfel i (so an `.off` mesh measures the map); through
/// Assimp the vertices come in the order the faces first use them, corners merged.
///
/// Normals: the file's; else the area-weighted vertex normals of its triangles; else (a point
/// cloud) estimate_normals(). Radii: complete_radii().

#include "levelset/surfels/cloud.h"

#include <filesystem>
#include <span>
#include <vector>

namespace levelset::surfels {

/// @throw Error (BadInput, naming the file) if it cannot be read or has no vertices
[[nodiscard]] SurfelCloud import_cloud(const std::filesystem::path& path);

/// Outward unit normals of a point cloud sampling a closed surface: the plane of each point's
/// `k` nearest neighbours (PCA), oriented consistently by propagation along a minimum spanning
/// tree of the neighbour graph that prefers neighbours with parallel planes (Hoppe et al. 1992,
/// "Surface reconstruction from unorganized points"), starting in each connected part from
/// the point farthest from the centroid, whose normal points away from it. Correct for shapes
/// that are not star-shaped, where "away from the centroid" is wrong.
[[nodiscard]] std::vector<Vec3> estimate_normals(std::span<const Vec3> points, int k = 12);

} // namespace levelset::surfels
