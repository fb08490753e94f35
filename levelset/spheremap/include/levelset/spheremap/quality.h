#pragma once
/// @file quality.h
/// @brief Quality measures of a spherical parameterization, with the one definition of a
/// fold that the pipeline's choice, the repair, the CLI, the stats and the viewer all use.
///
///  - mapped: surfels with a finite unit direction (must be all);
///  - folded: surfels with a consensus triangle of the surface fans (fans.h) that is not
///    positively oriented on the sphere (det[d_a, d_b, d_c] <= 0), or without a valid
///    direction. Only consensus triangles are tested: the fans are local and disagree where
///    the sampling is ambiguous, and a triangle only one fan has may have no orientation that
///    any map could keep;
///  - coincident: surfels whose direction is exactly another's (not one-to-one as stored);
///  - with a triangle mesh of the same vertices (vertex i = surfel i): triangles flipped on
///    the sphere (orientation on the sphere differs from the mesh's, which is taken relative
///    to the surfel normals), angle distortion (|corner angle on the sphere - corner angle on
///    the surface|, degrees) and area distortion (max(r, 1/r) with r the ratio of a
///    triangle's share of the total area on the sphere and on the surface), each as mean and
///    95th percentile.

#include "levelset/base/interrupter.h"
#include "levelset/base/vec.h"
#include "levelset/surfelgraph/fans.h"
#include "levelset/surfels/mesh.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace levelset::spheremap {

/// 1 for every folded surfel (see the file comment). @throw Error (BadInput) on mismatched sizes
[[nodiscard]] std::vector<std::uint8_t> find_folds(const surfelgraph::SurfaceFans& fans,
                                                   const std::vector<Vec3>& directions);
/// The number of folded surfels.
[[nodiscard]] std::size_t count_folds(const surfelgraph::SurfaceFans& fans, const std::vector<Vec3>& directions);

struct MeshQuality {
  std::size_t triangles = 0;
  std::size_t degenerate = 0; ///< collinear vertices: not measured (no orientation, angles or area)
  std::size_t unmapped = 0;  ///< with a vertex whose direction is not finite: not measured
  std::size_t collapsed = 0; ///< of zero area on the sphere (two vertices on one direction): not one-to-one
  std::size_t flipped = 0;   ///< orientation reversed on the sphere
  double flipped_fraction = 0.0; ///< of the measured triangles
  double angle_distortion_mean = 0.0; ///< degrees
  double angle_distortion_p95 = 0.0;  ///< degrees
  double area_distortion_mean = 1.0;  ///< >= 1, 1 = area-preserving (and where no triangle is measured)
  double area_distortion_p95 = 1.0;
};

struct QualityReport {
  std::size_t surfels = 0;
  std::size_t mapped = 0;          ///< surfels with a valid sphere direction
  std::size_t folded = 0;          ///< folded surfels (find_folds)
  std::size_t coincident = 0;      ///< surfels whose direction is exactly another's
  std::optional<MeshQuality> mesh;

  /// One-to-one: every surfel mapped to a direction of its own, none folded, no mesh
  /// triangle flipped or collapsed.
  [[nodiscard]] bool one_to_one() const;
  /// One line: "mapped 926/926 surfels, 0 folded; mesh: 0/1848 triangles flipped ...".
  [[nodiscard]] std::string summary() const;
};

/// Measures a parameterization given the original surfels (positions, normals) and
/// their sphere directions (same order).
/// @param mesh optional connectivity; its vertex count must equal the surfel count.
/// @param fans the surface's fans (build_surface_fans with default options if null)
/// @throw Error (BadInput) on size mismatch
[[nodiscard]] QualityReport measure_quality(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                            const std::vector<Vec3>& directions,
                                            const surfels::TriangleMesh* mesh = nullptr,
                                            Interrupter* interrupter = nullptr,
                                            const surfelgraph::SurfaceFans* fans = nullptr);

/// Surfels whose direction is exactly another's (the invalid ones left out): the map is not
/// one-to-one there (a limb that a conformal-like map crowds below the precision of the
/// stored float angles). @param positions if given (same size), a pair of surfels at one
/// position (a duplicate, which no map can part) is not counted.
[[nodiscard]] std::size_t coincident_directions(const std::vector<Vec3>& directions,
                                                const std::vector<Vec3>& positions = {});

/// The mesh part alone (flips and distortion). @throw Error (BadInput) on size mismatch
[[nodiscard]] MeshQuality measure_mesh_quality(const surfels::TriangleMesh& mesh, const std::vector<Vec3>& normals,
                                               const std::vector<Vec3>& directions);

} // namespace levelset::spheremap
