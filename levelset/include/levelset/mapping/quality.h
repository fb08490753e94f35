#pragma once
/// @file quality.h
/// @brief Quality measures of a spherical parameterization.
///
///  - surfels mapped: surfels with a finite unit direction (must be all);
///  - local fold-overs: a surfel whose k nearest neighbours (in 3D) change their cyclic
///    order around it between the surface (projected on the plane normal to the mean normal of
///    the neighbourhood, so sharp edges do not count) and the sphere
///    (projected on the sphere's tangent plane at its direction). An orientation-preserving
///    smooth map keeps that order, a fold reverses it;
///  - with a triangle mesh of the same vertices (`.off`, vertex i = surfel i): triangles
///    flipped on the sphere (orientation on the sphere differs from the mesh's, which is
///    taken relative to the surfel normals), angle distortion (|corner angle on the sphere
///    - corner angle on the surface|, degrees) and area distortion (max(r, 1/r) with r the
///    ratio of a triangle's share of the total area on the sphere and on the surface),
///    each as mean and 95th percentile.

#include "levelset/numerics/grid_geometry.h"
#include "levelset/base/interrupter.h"

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace levelset::mapping {

/// A triangle mesh: vertex positions and counter-clockwise (seen from outside) triangles.
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::size_t, 3>> triangles;
};

/// Reads an ASCII OFF file (triangles; polygons are fan-triangulated).
/// @throw std::runtime_error naming the file and line on malformed input
[[nodiscard]] TriangleMesh read_off(const std::string& path);

struct MeshQuality {
  std::size_t triangles = 0;
  std::size_t degenerate = 0; ///< collinear vertices: not measured (no orientation, angles or area)
  std::size_t collapsed = 0; ///< of zero area on the sphere (two vertices on one direction): not one-to-one
  std::size_t flipped = 0;   ///< orientation reversed on the sphere
  double flipped_fraction = 0.0; ///< of the measured triangles
  double angle_distortion_mean = 0.0; ///< degrees
  double angle_distortion_p95 = 0.0;  ///< degrees
  double area_distortion_mean = 0.0;  ///< >= 1, 1 = area-preserving
  double area_distortion_p95 = 0.0;
};

struct QualityReport {
  std::size_t surfels = 0;
  std::size_t mapped = 0;          ///< surfels with a valid sphere direction
  std::size_t local_foldovers = 0; ///< surfels whose neighbour order changes
  std::size_t coincident = 0;      ///< surfels whose direction is exactly another's
  int neighbours = 0;              ///< k used for the fold-over test
  std::optional<MeshQuality> mesh;
};

struct QualityOptions {
  int neighbours = 8; ///< k for the local fold-over test
};

/// Measures a parameterization given the original surfels (positions, normals) and
/// their sphere directions (same order).
/// @param mesh optional connectivity; its vertex count must equal the surfel count.
/// @throw std::invalid_argument on size mismatch
[[nodiscard]] QualityReport measure_quality(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                            const std::vector<Vec3>& directions,
                                            const TriangleMesh* mesh = nullptr,
                                            const QualityOptions& options = {},
                                            Interrupter* interrupter = nullptr);

/// Surfels whose direction is exactly another's (the invalid ones left out): the map is not
/// one-to-one there (a limb that a conformal-like map crowds below the precision of the
/// stored float angles). @param positions if given (same size), a pair of surfels at one
/// position (a duplicate, which no map can part) is not counted.
[[nodiscard]] std::size_t coincident_directions(const std::vector<Vec3>& directions,
                                                const std::vector<Vec3>& positions = {});

/// The mesh part alone (flips and distortion). @throw std::invalid_argument on size mismatch
[[nodiscard]] MeshQuality measure_mesh_quality(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                                               const std::vector<Vec3>& directions);

} // namespace levelset::mapping
