#pragma once
/// @file texture_mapper.h
/// @brief Anchor triangulation in the spherical parameter domain and per-surfel texture
/// coordinates / colours.
///
/// For each texture ID with anchors, the anchors' sphere directions are triangulated by
/// the spherical Delaunay triangulation = the convex hull of the unit vectors (Qhull), so
/// the phi seam is no special case. The hull is built with the origin as an extra point
/// and every facet touching the origin is dropped: for anchors spread over the sphere the
/// origin is interior and nothing is dropped; for anchors in one hemisphere this removes
/// the "outer" faces; for exactly 3 anchors the single spherical triangle remains.
/// A surfel whose direction d lies in an anchor triangle (a, b, c) (det(a,b,d), det(b,c,d),
/// det(c,a,d) >= 0) gets the barycentric interpolation of the anchors' (u, v). The weights
/// are perspective-correct: mu = (det(d,b,c), det(a,d,c), det(a,b,d)) divided by the anchors'
/// distances r_k from the sphere centre on the surface, normalised to sum 1 -- the
/// barycentric coordinates of the point where the ray d meets the plane through the three
/// anchor surfels. So three anchors on a flat patch reproduce the affine map of their
/// triangle exactly (radial projection). Without distances (r_k = 1) this is the gnomonic
/// interpolation. A surfel in no triangle keeps texture 0 with its default (u, v). Where
/// patches overlap the higher texture ID wins.

#include "levelset/base/interrupter.h"
#include "levelset/texturemap/anchors.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/texturemap/textures.h"

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace levelset::texturemap {

/// Spherical Delaunay triangulation of the anchors of one texture.
class AnchorTriangulation {
public:
  /// @param directions unit vectors of the anchors (>= 3, not all on one great circle)
  /// @param uvs        their texture coordinates (same size)
  /// @param distances  the anchors' distances from the sphere centre on the surface (same
  ///                   size, > 0), for perspective-correct weights; empty: all 1
  /// @throw AnchorError for fewer than 3 anchors, coincident anchors or a degenerate set.
  AnchorTriangulation(std::vector<Vec3> directions, std::vector<Vec2> uvs, std::vector<double> distances = {});

  struct Hit {
    std::size_t triangle = 0;
    Vec3 barycentric{0.0}; ///< weights of the triangle's corners, sum 1, all >= 0
  };
  /// The triangle containing direction d (need not be unit), if any.
  [[nodiscard]] std::optional<Hit> locate(const Vec3& d) const;
  /// Interpolated (u, v) at a hit.
  [[nodiscard]] Vec2 interpolate(const Hit& hit) const;

  /// Corner anchor indices of every triangle, counter-clockwise seen from outside.
  [[nodiscard]] const std::vector<std::array<std::size_t, 3>>& triangles() const { return triangles_; }
  [[nodiscard]] const std::vector<Vec3>& directions() const { return directions_; }
  [[nodiscard]] const std::vector<Vec2>& uvs() const { return uvs_; }

private:
  std::vector<Vec3> directions_;
  std::vector<Vec2> uvs_;
  std::vector<double> distances_;
  std::vector<std::array<std::size_t, 3>> triangles_;
  std::vector<Vec3> cap_axis_; ///< per triangle: normalised corner sum (bounding cap test)
  std::vector<double> cap_cos_;
};

/// Per-surfel result of the mapping.
struct SurfelMapping {
  std::vector<std::uint8_t> texture; ///< #S texture IDs 0..7
  std::vector<Vec2> uv;              ///< #S texture coordinates
  std::vector<std::uint8_t> anchored; ///< #S: 1 if inside an anchor triangle, 0 if default coordinates
  std::array<std::size_t, kMaxTextures> per_texture{}; ///< surfels per texture ID
};

/// The triangulation of the anchors of one texture ID (in the order of `anchors`), none if it
/// has no anchors. @param positions as for map_coordinates (may be null)
/// @throw AnchorError if it has 1 or 2 anchors, or they are degenerate.
[[nodiscard]] std::optional<AnchorTriangulation> texture_triangulation(const spheremap::Parameterization& param,
                                                                       const std::vector<ResolvedAnchor>& anchors,
                                                                       const std::vector<Vec3>* positions,
                                                                       int texture);

/// Assigns every surfel a texture ID and (u, v) from the anchors (see file comment).
/// @param positions the surfels' positions on the surface (#S), for perspective-correct
///                  weights (distance of each anchor surfel from param.frame.center); may be null
/// @throw AnchorError if a texture has 1 or 2 anchors, or its anchors are degenerate.
[[nodiscard]] SurfelMapping map_coordinates(const spheremap::Parameterization& param,
                                            const std::vector<ResolvedAnchor>& anchors,
                                            const std::vector<Vec3>* positions = nullptr,
                                            Interrupter* interrupter = nullptr);

/// Footprint of every surfel in texture space: radius_i times the local scale |d uv / d x|
/// estimated from its k nearest neighbours (seam-aware for repeat wrapping).
[[nodiscard]] std::vector<Vec2> texture_footprints(const std::vector<Vec3>& positions,
                                                   const std::vector<double>& radii,
                                                   const SurfelMapping& mapping, int neighbours = 8);

/// Looks every surfel's colour up in its texture (sRGB, [0,1]). Surfels whose texture is
/// not loaded keep `fallback` (their original colour; if empty, mid grey).
/// @throw TextureError from the lookups
[[nodiscard]] std::vector<glm::dvec3> lookup_colours(const SurfelMapping& mapping, const TextureSet& textures,
                                                     const std::vector<Vec2>& footprints,
                                                     const std::vector<glm::dvec3>& fallback = {},
                                                     Interrupter* interrupter = nullptr);

} // namespace levelset::texturemap
