#pragma once
/// @file texture_jacobian.h
/// @brief How a surfel's texture coordinates change across its splat: the local Jacobian of
/// surface -> texture space, estimated from the neighbours' (u, v), so a renderer can look the
/// texture up at every fragment of a splat instead of once per surfel.
///
/// The Jacobian of surfel i is stored as the 3D gradients of u and of v, both in the surfel's
/// tangent plane (a 2x3 matrix J): a point p on its disc has the texture coordinates
/// uv_i + J (p - x_i). It is the least-squares fit over the k nearest neighbours of the same
/// texture ID of J d_j = uv_j - uv_i, with d_j the neighbour's offset projected into the
/// tangent plane. Differences of (u, v) are taken modulo 1 (to the nearest periodic copy), so
/// a surfel beside the seam u = 0 / 1 (phi = 0 of the default coordinates) has the gradient
/// of its surroundings, not a jump across the whole texture.

#include "levelset/base/interrupter.h"
#include "levelset/base/vec.h"
#include "levelset/surfels/model.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace levelset::texturemap {

/// The gradients of u and v on the surface (tangent vectors, texture units per model unit).
struct UvGradient {
  Vec3 u{0.0};
  Vec3 v{0.0};
  /// The texture coordinates at `offset` from the surfel's centre, relative to its own.
  [[nodiscard]] Vec2 apply(const Vec3& offset) const {
    return {glm::dot(u, offset), glm::dot(v, offset)};
  }
};

/// b - a with each coordinate moved by a whole number into [-0.5, 0.5): the difference of two
/// texture coordinates on a periodic texture.
[[nodiscard]] Vec2 periodic_difference(const Vec2& a, const Vec2& b);

/// The Jacobian of every surfel (see the file comment). A surfel whose neighbours of its
/// texture do not span its tangent plane (fewer than two, or all on a line) gets zero gradients.
/// @param texture_ids #S texture IDs, or empty (one texture)
/// @param neighbours  k of the fit (>= 2)
/// @throw Error (Usage) on mismatched sizes or k < 2; Cancelled
[[nodiscard]] std::vector<UvGradient>
estimate_uv_gradients(std::span<const Vec3> positions, std::span<const Vec3> normals,
                      std::span<const Vec2> uvs, std::span<const std::uint8_t> texture_ids = {},
                      int neighbours = 8, Interrupter* interrupter = nullptr);

/// What a textured render draws besides the splats: every surfel's texture ID, (u, v) and
/// Jacobian.
struct SurfelTexturing {
  std::vector<std::uint8_t> texture_ids;
  std::vector<Vec2> uvs;
  std::vector<UvGradient> gradients;
};

/// The texturing a mapped model stores (TEXTURE_UV, the texture ID of the FLAGS bits 28-30,
/// 0 where a surfel is not flagged as mapped), its Jacobians estimated here.
/// @throw Error (BadInput) if the model stores no TEXTURE_UV; Cancelled
[[nodiscard]] SurfelTexturing stored_texturing(const surfels::LoadedModel& model,
                                               Interrupter* interrupter = nullptr);

} // namespace levelset::texturemap
