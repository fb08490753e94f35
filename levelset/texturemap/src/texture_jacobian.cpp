// Least-squares texture-space Jacobians of surfels from their neighbours' texture coordinates.
#include "levelset/texturemap/texture_jacobian.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "levelset/surfels/neighbor_query.h"
#include "levelset/surfels/sfl_bridge.h"

#include <cmath>
#include <string>

namespace levelset::texturemap {
namespace {

/// Fits J (2x2, in the tangent basis t1, t2) to J d = duv over the neighbours by the normal
/// equations: J = B A^-1 with A = sum d d^T, B = sum duv d^T.
UvGradient fit_gradient(std::size_t i, std::span<const Vec3> positions,
                        std::span<const Vec3> normals, std::span<const Vec2> uvs,
                        std::span<const std::uint8_t> texture_ids,
                        std::span<const surfels::Neighbor> neighbours) {
  const Vec3 n = glm::normalize(normals[i]);
  const Vec3 t1 = orthogonal(n), t2 = glm::cross(n, t1);
  double a11 = 0, a12 = 0, a22 = 0;          // A
  double bu1 = 0, bu2 = 0, bv1 = 0, bv2 = 0; // B, row u and row v
  int used = 0;
  for (const surfels::Neighbor& nb : neighbours) {
    const std::size_t j = nb.index;
    if (j == i || (!texture_ids.empty() && texture_ids[j] != texture_ids[i])) continue;
    const Vec3 d = positions[j] - positions[i];
    const double s = glm::dot(d, t1), t = glm::dot(d, t2);
    const Vec2 duv = periodic_difference(uvs[i], uvs[j]);
    a11 += s * s;
    a12 += s * t;
    a22 += t * t;
    bu1 += duv.x * s;
    bu2 += duv.x * t;
    bv1 += duv.y * s;
    bv2 += duv.y * t;
    ++used;
  }
  const double det = a11 * a22 - a12 * a12, trace = a11 + a22;
  if (used < 2 || !(det > 1e-6 * trace * trace)) return {}; // the offsets do not span the plane
  // A^-1 = [a22 -a12; -a12 a11] / det
  const double ju1 = (bu1 * a22 - bu2 * a12) / det, ju2 = (bu2 * a11 - bu1 * a12) / det;
  const double jv1 = (bv1 * a22 - bv2 * a12) / det, jv2 = (bv2 * a11 - bv1 * a12) / det;
  return {ju1 * t1 + ju2 * t2, jv1 * t1 + jv2 * t2};
}

} // namespace

Vec2 periodic_difference(const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  return d - glm::floor(d + Vec2(0.5));
}

std::vector<UvGradient> estimate_uv_gradients(std::span<const Vec3> positions,
                                              std::span<const Vec3> normals,
                                              std::span<const Vec2> uvs,
                                              std::span<const std::uint8_t> texture_ids,
                                              int neighbours, Interrupter* interrupter) {
  const std::size_t n = positions.size();
  if (normals.size() != n || uvs.size() != n || (!texture_ids.empty() && texture_ids.size() != n))
    throw usage_error("estimate_uv_gradients: positions, normals, texture coordinates and texture "
                      "IDs differ in size");
  if (neighbours < 2)
    throw usage_error("estimate_uv_gradients: needs at least 2 neighbours, not " +
                      std::to_string(neighbours));
  const StageScope stage(interrupter, "texture jacobians");
  std::vector<UvGradient> gradients(n);
  if (n < 3) return gradients;
  const surfels::NeighborQuery tree(positions);
  const std::size_t k = std::size_t(neighbours) + 1; // the surfel itself is its nearest
  parallel_for_blocks(n, interrupter, [&](std::size_t i) {
    std::vector<surfels::Neighbor> nn;
    tree.knn(positions[i], k, nn);
    gradients[i] = fit_gradient(i, positions, normals, uvs, texture_ids, nn);
  });
  return gradients;
}

SurfelTexturing stored_texturing(const surfels::LoadedModel& model, Interrupter* interrupter) {
  SurfelTexturing t;
  t.uvs = surfels::stored_texture_uvs(model.scene);
  if (t.uvs.empty())
    throw bad_input("the model stores no texture coordinates (TEXTURE_UV): map it first");
  t.texture_ids = surfels::stored_texture_ids(model.scene);
  t.gradients = estimate_uv_gradients(model.cloud.positions, model.cloud.normals, t.uvs,
                                      t.texture_ids, 8, interrupter);
  return t;
}

} // namespace levelset::texturemap
