// Angle and area distortion of a texture mapping (see texture_distortion.h).
#include "levelset/texturemap/texture_distortion.h"

#include "levelset/base/error.h"
#include "levelset/spheremap/quality.h"
#include "levelset/surfels/mesh.h"

#include <glm/common.hpp>

#include <cmath>
#include <string>

namespace levelset::texturemap {

// The sphere map's measures (spheremap::measure_mesh_quality) of a mesh whose "directions"
// are the image points lifted onto the plane z = 1: there the angles and area ratios are the
// image's, and the orientation test of the sphere is the sign of the signed area in the image.
// Every measured triangle gets corners of its own, so each is unwrapped on its own.
TextureDistortion measure_texture_distortion(const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                             const std::vector<Vec3>& positions, const std::vector<Vec2>& uv,
                                             const std::vector<std::uint8_t>& member, double aspect,
                                             int orientation) {
  if (uv.size() != positions.size() || member.size() != positions.size())
    throw usage_error("measure_texture_distortion: " + std::to_string(positions.size()) + " positions, " +
                      std::to_string(uv.size()) + " uv, " + std::to_string(member.size()) + " members");
  if (!(aspect > 0.0) || !std::isfinite(aspect)) aspect = 1.0;
  surfels::TriangleMesh mesh;
  std::vector<Vec2> image;
  std::size_t positive = 0;
  for (const auto& t : triangles) {
    if (t[0] >= positions.size() || t[1] >= positions.size() || t[2] >= positions.size())
      throw usage_error("measure_texture_distortion: a triangle names a surfel out of range");
    if (!member[t[0]] || !member[t[1]] || !member[t[2]]) continue;
    const std::size_t first = mesh.vertices.size();
    for (int k = 0; k < 3; ++k) {
      const Vec2 q = uv[t[std::size_t(k)]];
      image.push_back(Vec2(aspect, 1.0) * (q - glm::round(q - uv[t[0]]))); // unwrapped to the first corner's period
      mesh.vertices.push_back(positions[t[std::size_t(k)]]);
    }
    mesh.triangles.push_back({first, first + 1, first + 2});
    const Vec2 e1 = image[first + 1] - image[first], e2 = image[first + 2] - image[first];
    positive += e1.x * e2.y - e1.y * e2.x > 0.0 ? 1 : 0;
  }
  if (orientation == 0) orientation = 2 * positive >= mesh.triangles.size() ? 1 : -1;
  std::vector<Vec3> lifted(image.size());
  for (std::size_t k = 0; k < image.size(); ++k) // a mirror where the expected orientation is clockwise
    lifted[k] = orientation > 0 ? Vec3(image[k], 1.0) : Vec3(image[k].y, image[k].x, 1.0);
  const spheremap::MeshQuality q = spheremap::measure_mesh_quality(mesh, {}, lifted);
  TextureDistortion d;
  d.triangles = q.triangles - q.degenerate - q.unmapped;
  d.inverted = q.flipped + q.collapsed;
  d.angle_mean = q.angle_distortion_mean;
  d.angle_p95 = q.angle_distortion_p95;
  d.area_mean = q.area_distortion_mean;
  d.area_p95 = q.area_distortion_p95;
  return d;
}

std::map<int, TextureDistortion> texture_distortion_by_id(const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                                          const std::vector<Vec3>& positions,
                                                          const std::vector<std::uint8_t>& texture,
                                                          const std::vector<Vec2>& uv,
                                                          const std::map<int, double>& aspects) {
  if (texture.size() != positions.size())
    throw usage_error("texture_distortion_by_id: texture IDs differ in size from the positions");
  std::map<int, TextureDistortion> out;
  std::array<bool, 256> present{};
  for (const std::uint8_t id : texture) present[id] = true;
  std::vector<std::uint8_t> member(texture.size());
  for (int id = 0; id < 256; ++id) {
    if (!present[std::size_t(id)]) continue;
    for (std::size_t i = 0; i < texture.size(); ++i) member[i] = texture[i] == id ? 1 : 0;
    const auto aspect = aspects.find(id);
    out[id] = measure_texture_distortion(triangles, positions, uv, member, aspect == aspects.end() ? 1.0 : aspect->second);
  }
  return out;
}

} // namespace levelset::texturemap
