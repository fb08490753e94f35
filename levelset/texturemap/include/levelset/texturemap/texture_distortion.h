#pragma once
/// @file texture_distortion.h
/// @brief How a texture mapping (surface -> texture space) distorts angles and areas: each
/// triangle of surfels against its image in (u, v), over the surfels of one texture.
///
/// The measures are those of the sphere map's quality (spheremap/quality.h, the same code),
/// here of the map into the image: angle distortion is |corner angle on the surface - corner angle in the
/// image| in degrees, over every corner; area distortion is max(r, 1/r) of r = (the triangle's
/// share of the set's area in the image) / (its share on the surface), 1 for a map of one
/// scale. Texture space is measured in image proportions (u scaled by width / height), so a
/// circle in the image is a circle here. A triangle's (u, v) are unwrapped by whole periods
/// to its first corner's (repeat wrapping across the phi seam).

#include "levelset/base/vec.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

namespace levelset::texturemap {

struct TextureDistortion {
  std::size_t triangles = 0; ///< measured: all three surfels in the set, not degenerate
  std::size_t inverted = 0;  ///< of those, with the orientation in (u, v) opposite to the expected one, or none
  double angle_mean = 0.0;   ///< degrees
  double angle_p95 = 0.0;    ///< degrees
  double area_mean = 1.0;
  double area_p95 = 1.0;
};

/// Distortion of the map surface -> (u, v) over `triangles` whose three surfels are members.
/// @param triangles   surfel indices, counter-clockwise seen from outside
/// @param member      per surfel: nonzero if in the measured set (#S)
/// @param aspect      the image's width / height (u is scaled by it)
/// @param orientation the expected sign of a triangle's signed area in (u, v), +1 or -1; 0: the
///                    majority's
[[nodiscard]] TextureDistortion measure_texture_distortion(const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                                           const std::vector<Vec3>& positions,
                                                           const std::vector<Vec2>& uv,
                                                           const std::vector<std::uint8_t>& member,
                                                           double aspect = 1.0, int orientation = 0);

/// The distortion of every texture ID present, over the triangles whose three surfels carry it.
/// @param aspects the image's width / height per ID (missing IDs: 1)
[[nodiscard]] std::map<int, TextureDistortion> texture_distortion_by_id(
    const std::vector<std::array<std::uint32_t, 3>>& triangles, const std::vector<Vec3>& positions,
    const std::vector<std::uint8_t>& texture, const std::vector<Vec2>& uv, const std::map<int, double>& aspects = {});

} // namespace levelset::texturemap
