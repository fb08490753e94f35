#include "levelset/surfels/sfl_bridge.h"

#include "levelset/base/error.h"
#include "levelset/base/spherical.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace levelset::surfels {
namespace {

/// A set's object -> world transform (row-major in SFL) split into its linear part, the
/// normal matrix (inverse transpose) and the translation.
struct SetTransform {
  glm::dmat3 linear{1.0};
  glm::dmat3 normal{1.0};
  Vec3 translation{0.0};
  double radius_scale = 1.0; ///< cbrt |det linear|: how the transform scales a splat
};

SetTransform set_transform(const sfl::SurfelSet& set) {
  const sfl::Mat4f m = set.transform_or_identity();
  SetTransform t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t.linear[c][r] = m[std::size_t(r * 4 + c)]; // glm is column-major
  t.translation = Vec3(m[3], m[7], m[11]);
  const double det = glm::determinant(t.linear);
  const bool invertible = std::abs(det) > 1e-300;
  t.normal = invertible ? glm::transpose(glm::inverse(t.linear)) : glm::dmat3(1.0);
  t.radius_scale = invertible ? std::cbrt(std::abs(det)) : 1.0;
  return t;
}

Vec3 to_vec(const sfl::Vec3f& v) { return {v.x, v.y, v.z}; }
sfl::Vec3f to_sfl(const Vec3& v) { return {float(v.x), float(v.y), float(v.z)}; }

bool is_rgb_like(sfl::ColorModel model) {
  return model == sfl::ColorModel::Rgb || model == sfl::ColorModel::Rgba || model == sfl::ColorModel::L ||
         model == sfl::ColorModel::LA;
}

std::uint8_t to_byte(double channel) { return std::uint8_t(std::clamp(channel, 0.0, 1.0) * 255.0 + 0.5); }

void check_size(const sfl::Scene& scene, std::size_t n, const char* what) {
  const std::size_t have = surfel_count(scene);
  if (have != n)
    throw bad_input(std::string(what) + " has " + std::to_string(n) + " surfels, the model " + std::to_string(have));
}

/// The stored angles are the world frame's: theta from +Z, phi from +X towards +Y.
const Vec3 kWorldPole{0, 0, 1};
const Vec3 kWorldZero{1, 0, 0};

sfl::Vec2f stored_angles(const Vec3& direction) {
  const Vec2 a = spherical_angles(direction, kWorldPole, kWorldZero);
  return {float(a.x), float(a.y)};
}

Vec3 stored_direction(const sfl::Vec2f& angles) {
  return spherical_direction({angles.x, angles.y}, kWorldPole, kWorldZero);
}

/// Calls fn(resolution, first surfel index) for the default resolution of every set with one.
template <typename Scene, typename Fn>
void for_each_resolution(Scene& scene, Fn&& fn) {
  std::size_t first = 0;
  for (auto& set : scene.sets) {
    if (set.resolutions().empty()) continue;
    fn(set, first);
    first += set.default_resolution().size();
  }
}

} // namespace

std::size_t surfel_count(const sfl::Scene& scene) {
  std::size_t n = 0;
  for (const sfl::SurfelSet& set : scene.sets)
    if (!set.resolutions().empty()) n += set.default_resolution().size();
  return n;
}

SurfelCloud cloud_from_scene(const sfl::Scene& scene) {
  SurfelCloud cloud;
  bool all_coloured = true;
  std::size_t index = 0;
  for (std::size_t s = 0; s < scene.sets.size(); ++s) {
    const sfl::SurfelSet& set = scene.sets[s];
    if (set.resolutions().empty()) continue;
    const sfl::Resolution& res = set.default_resolution();
    if (res.empty()) continue;
    const std::string name = set.identifier_or_default(s);
    if (!res.has(sfl::Property::Position))
      throw bad_input("surfel set " + name + " has no positions", {.surfel = index});
    if (!res.has(sfl::Property::Normal)) throw bad_input("surfel set " + name + " has no normals", {.surfel = index});
    const SetTransform t = set_transform(set);
    const auto p = res.positions();
    const auto n = res.normals();
    const auto r = res.radii();
    const auto c = res.diffuse_colors();
    const bool coloured = !c.empty() && is_rgb_like(set.properties().color_model());
    all_coloured = all_coloured && coloured;
    for (std::size_t i = 0; i < res.size(); ++i) {
      cloud.positions.push_back(t.linear * to_vec(p[i]) + t.translation);
      const Vec3 normal = t.normal * to_vec(n[i]);
      const double length = glm::length(normal);
      cloud.normals.push_back(length > 0.0 ? normal / length : Vec3(0, 0, 1));
      cloud.radii.push_back(r.empty() ? 0.0 : double(r[i]) * t.radius_scale);
      if (coloured) cloud.colours.emplace_back(c[i].r / 255.0, c[i].g / 255.0, c[i].b / 255.0);
    }
    index += res.size();
  }
  if (cloud.empty()) throw bad_input("the model has no surfels");
  if (!all_coloured) cloud.colours.clear();
  complete_radii(cloud);
  return cloud;
}

sfl::Scene scene_from_cloud(const SurfelCloud& cloud, const std::string& title) {
  const std::size_t n = cloud.size();
  if (cloud.normals.size() != n || (!cloud.radii.empty() && cloud.radii.size() != n) ||
      (!cloud.colours.empty() && cloud.colours.size() != n))
    throw bad_input("scene_from_cloud: the surfel arrays differ in size");
  sfl::PropertySet props({sfl::Property::Position, sfl::Property::Normal, sfl::Property::Radius});
  if (!cloud.colours.empty()) {
    props.add(sfl::Property::DiffuseColor);
    props.set_color_model(sfl::ColorModel::Rgb);
  }
  sfl::Scene scene = sfl::make_scene(props, n);
  scene.header.title = title;
  sfl::Resolution& res = scene.sets[0].mutable_default_resolution();
  auto p = res.mutable_positions();
  auto normals = res.mutable_normals();
  auto r = res.mutable_radii();
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = to_sfl(cloud.positions[i]);
    normals[i] = to_sfl(cloud.normals[i]);
    r[i] = cloud.radii.empty() ? 0.0f : float(cloud.radii[i]);
  }
  if (!cloud.colours.empty()) {
    auto c = res.mutable_diffuse_colors();
    for (std::size_t i = 0; i < n; ++i)
      c[i] = {to_byte(cloud.colours[i].x), to_byte(cloud.colours[i].y), to_byte(cloud.colours[i].z), 255};
  }
  return scene;
}

void store_surfels(sfl::Scene& scene, std::span<const Vec3> positions, std::span<const Vec3> normals) {
  check_size(scene, positions.size(), "the positions");
  check_size(scene, normals.size(), "the normals");
  for_each_resolution(scene, [&](sfl::SurfelSet& set, std::size_t first) {
    const SetTransform t = set_transform(set);
    const glm::dmat3 to_object = glm::inverse(t.linear);
    const glm::dmat3 to_object_normal = glm::transpose(t.linear); // inverse of the normal matrix
    sfl::Resolution& res = set.mutable_default_resolution();
    auto p = res.mutable_positions();
    auto n = res.mutable_normals();
    for (std::size_t i = 0; i < p.size(); ++i) {
      p[i] = to_sfl(to_object * (positions[first + i] - t.translation));
      Vec3 normal = to_object_normal * normals[first + i];
      const double length = glm::length(normal);
      if (length > 0.0) normal /= length;
      n[i] = to_sfl(normal);
    }
  });
}

void store_directions(sfl::Scene& scene, std::span<const Vec3> directions) {
  check_size(scene, directions.size(), "the parameterization");
  for_each_resolution(scene, [&](sfl::SurfelSet& set, std::size_t first) {
    if (!set.properties().has(sfl::Property::NormalInfoThetaPhi)) set.add_property(sfl::Property::NormalInfoThetaPhi);
    sfl::Resolution& res = set.mutable_default_resolution();
    auto tp = res.mutable_column<sfl::Vec2f>(sfl::Property::NormalInfoThetaPhi);
    for (std::size_t i = 0; i < res.size(); ++i) tp[i] = stored_angles(directions[first + i]);
  });
}

bool has_directions(const sfl::Scene& scene) {
  bool any = false;
  for (const sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty() || set.default_resolution().empty()) continue;
    if (!set.default_resolution().has(sfl::Property::NormalInfoThetaPhi)) return false;
    any = true;
  }
  return any;
}

std::vector<Vec3> stored_directions(const sfl::Scene& scene) {
  if (!has_directions(scene))
    throw bad_input("the model has no stored parameterization (NORMAL_INFO_THETA_PHI); "
                    "run `surfeltex parameterize` first");
  std::vector<Vec3> directions;
  directions.reserve(surfel_count(scene));
  for_each_resolution(scene, [&](const sfl::SurfelSet& set, std::size_t) {
    const auto tp = set.default_resolution().column<sfl::Vec2f>(sfl::Property::NormalInfoThetaPhi);
    for (const sfl::Vec2f& angles : tp) directions.push_back(stored_direction(angles));
  });
  return directions;
}

std::vector<Vec3> round_to_stored(std::span<const Vec3> directions) {
  // Through an array of the stored type: GCC 12's SLP vectorizer drops a double -> float ->
  // double round trip kept in registers (-O2 and up).
  std::vector<sfl::Vec2f> stored(directions.size());
  for (std::size_t i = 0; i < stored.size(); ++i) stored[i] = stored_angles(directions[i]);
  std::vector<Vec3> rounded(directions.size());
  for (std::size_t i = 0; i < stored.size(); ++i) rounded[i] = stored_direction(stored[i]);
  return rounded;
}

std::vector<std::uint8_t> stored_texture_ids(const sfl::Scene& scene) {
  std::vector<std::uint8_t> ids(surfel_count(scene), 0);
  for_each_resolution(scene, [&](const sfl::SurfelSet& set, std::size_t first) {
    const auto flags = set.default_resolution().flags();
    for (std::size_t i = 0; i < flags.size(); ++i)
      if ((flags[i] & kFlagsMapped) != 0) ids[first + i] = std::uint8_t((flags[i] & kFlagsTextureMask) >> kFlagsTextureShift);
  });
  return ids;
}

std::vector<Vec2> stored_texture_uvs(const sfl::Scene& scene) {
  std::vector<Vec2> uvs;
  bool all = true;
  for_each_resolution(scene, [&](const sfl::SurfelSet& set, std::size_t) {
    const auto stored = set.default_resolution().texture_uvs();
    if (stored.size() != set.default_resolution().size()) all = false;
    for (const sfl::Vec2f& uv : stored) uvs.emplace_back(uv.x, uv.y);
  });
  if (!all) uvs.clear();
  return uvs;
}

void store_colours(sfl::Scene& scene, std::span<const Vec3> colours) {
  check_size(scene, colours.size(), "the colours");
  for_each_resolution(scene, [&](sfl::SurfelSet& set, std::size_t first) {
    sfl::PropertySet props = set.properties();
    if (!props.stores(sfl::Property::DiffuseColor) || !is_rgb_like(props.color_model())) {
      props.add(sfl::Property::DiffuseColor);
      if (props.color_model() != sfl::ColorModel::Rgba) props.set_color_model(sfl::ColorModel::Rgb);
    }
    if (!(props == set.properties())) set.set_properties(props);
    auto c = set.mutable_default_resolution().mutable_diffuse_colors();
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Vec3& colour = colours[first + i];
      c[i].r = to_byte(colour.x);
      c[i].g = to_byte(colour.y);
      c[i].b = to_byte(colour.z);
    }
  });
}

void store_texture_uvs(sfl::Scene& scene, std::span<const Vec2> uvs) {
  check_size(scene, uvs.size(), "the texture coordinates");
  for_each_resolution(scene, [&](sfl::SurfelSet& set, std::size_t first) {
    if (!set.properties().has(sfl::Property::TextureUv)) set.add_property(sfl::Property::TextureUv);
    auto uv = set.mutable_default_resolution().mutable_texture_uvs();
    for (std::size_t i = 0; i < uv.size(); ++i) uv[i] = {float(uvs[first + i].x), float(uvs[first + i].y)};
  });
}

void store_texture_mapping(sfl::Scene& scene, std::span<const std::uint8_t> texture_ids, std::span<const Vec2> uvs,
                           std::span<const Vec3> colours) {
  check_size(scene, texture_ids.size(), "the mapping");
  for (std::size_t i = 0; i < texture_ids.size(); ++i)
    if (texture_ids[i] > 7) throw bad_input("texture ID " + std::to_string(texture_ids[i]) + " above 7", {.surfel = i});
  store_texture_uvs(scene, uvs);
  store_colours(scene, colours);
  for_each_resolution(scene, [&](sfl::SurfelSet& set, std::size_t first) {
    if (!set.properties().has(sfl::Property::Flags)) set.add_property(sfl::Property::Flags);
    auto flags = set.mutable_default_resolution().mutable_flags();
    for (std::size_t i = 0; i < flags.size(); ++i)
      flags[i] = (flags[i] & ~(kFlagsTextureMask | kFlagsMapped)) |
                 (std::uint32_t(texture_ids[first + i]) << kFlagsTextureShift) | kFlagsMapped;
  });
}

namespace {

/// Copies every stored column of surfel `from` to surfel `to` of one resolution.
void copy_surfel(sfl::Resolution& res, std::size_t from, std::size_t to) {
  auto copy = [&]<typename T>(sfl::Property p) {
    const auto column = res.mutable_column<T>(p);
    column[to] = column[from];
  };
  for (const sfl::Property p : res.columns()) {
    switch (p) {
    case sfl::Property::Radius:
    case sfl::Property::Weight:
    case sfl::Property::Isovalue:
    case sfl::Property::CameraDepth: copy.operator()<float>(p); break;
    case sfl::Property::TextureUv:
    case sfl::Property::NormalInfoThetaPhi: copy.operator()<sfl::Vec2f>(p); break;
    case sfl::Property::AmbientColor:
    case sfl::Property::DiffuseColor:
    case sfl::Property::SpecularColor: copy.operator()<sfl::Rgba8>(p); break;
    case sfl::Property::AmbientCoeff:
    case sfl::Property::DiffuseCoeff:
    case sfl::Property::SpecularCoeff:
    case sfl::Property::Shininess:
    case sfl::Property::CameraId: copy.operator()<std::uint8_t>(p); break;
    case sfl::Property::Flags:
    case sfl::Property::OriginCell: copy.operator()<std::uint32_t>(p); break;
    case sfl::Property::TangentAxes: copy.operator()<sfl::TangentAxes>(p); break;
    case sfl::Property::CameraXy: copy.operator()<sfl::Vec2u16>(p); break;
    default: copy.operator()<sfl::Vec3f>(p); break; // positions, normals, sampling density, rays
    }
  }
}

/// Two unit vectors spanning the plane orthogonal to unit n.
std::pair<Vec3, Vec3> tangents(const Vec3& n) {
  const Vec3 helper = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 t1 = glm::normalize(glm::cross(n, helper));
  return {t1, glm::cross(n, t1)};
}

} // namespace

void insert_surfels(sfl::Scene& scene, const InsertedSurfels& inserted) {
  const std::size_t count = inserted.size(), existing = surfel_count(scene);
  const SurfelCloud& added = inserted.surfels;
  if (added.positions.size() != count || added.normals.size() != count || added.radii.size() != count ||
      (!added.colours.empty() && added.colours.size() != count) ||
      (!inserted.directions.empty() && inserted.directions.size() != count) ||
      (!inserted.uvs.empty() && inserted.uvs.size() != count) ||
      (!inserted.flags.empty() && inserted.flags.size() != count))
    throw bad_input("insert_surfels: the arrays of the inserted surfels differ in size");
  for (std::size_t k = 0; k < count; ++k)
    if (inserted.parent[k] >= existing)
      throw bad_input("insert_surfels: parent " + std::to_string(inserted.parent[k]) + " out of range (" +
                      std::to_string(existing) + " surfels)");
  // The inserted surfels of each set, in the given order.
  std::vector<std::vector<std::size_t>> per_set(scene.sets.size());
  std::vector<std::pair<std::size_t, std::size_t>> set_of; // (set, first surfel index) per set in scene order
  for_each_resolution(scene, [&](sfl::SurfelSet& set, std::size_t first) {
    set_of.emplace_back(std::size_t(&set - scene.sets.data()), first);
  });
  for (std::size_t k = 0; k < count; ++k) {
    const auto it = std::upper_bound(set_of.begin(), set_of.end(), inserted.parent[k],
                                     [](std::size_t i, const auto& entry) { return i < entry.second; });
    per_set[std::prev(it)->first].push_back(k);
  }
  for (const auto& [set_index, first] : set_of) {
    const std::vector<std::size_t>& mine = per_set[set_index];
    if (mine.empty()) continue;
    sfl::SurfelSet& set = scene.sets[set_index];
    const SetTransform t = set_transform(set);
    const glm::dmat3 to_object = glm::inverse(t.linear);
    const glm::dmat3 to_object_normal = glm::transpose(t.linear);
    sfl::Resolution& res = set.mutable_default_resolution();
    const std::size_t old_size = res.size();
    const sfl::NormalCompression compression = set.properties().normal_compression();
    std::vector<std::uint32_t> codes = res.normal_codes(); // resize() drops them: the originals keep theirs
    res.resize(old_size + mine.size());
    for (std::size_t j = 0; j < mine.size(); ++j) {
      const std::size_t k = mine[j], at = old_size + j;
      copy_surfel(res, inserted.parent[k] - first, at);
      res.mutable_positions()[at] = to_sfl(to_object * (added.positions[k] - t.translation));
      Vec3 normal = to_object_normal * added.normals[k];
      if (const double length = glm::length(normal); length > 0.0) normal /= length;
      res.mutable_normals()[at] = to_sfl(normal);
      if (!codes.empty()) codes.push_back(sfl::encode_normal(compression, normal.x, normal.y, normal.z));
      const double radius = added.radii[k] / t.radius_scale;
      if (res.has(sfl::Property::Radius)) res.mutable_radii()[at] = float(radius);
      if (res.has(sfl::Property::TangentAxes)) {
        const auto [t1, t2] = tangents(glm::normalize(added.normals[k]));
        const Vec3 a = to_object * (added.radii[k] * t1), b = to_object * (added.radii[k] * t2);
        res.mutable_tangent_axes()[at] = {to_sfl(a), to_sfl(b)};
      }
      if (!added.colours.empty() && res.has(sfl::Property::DiffuseColor)) {
        sfl::Rgba8& c = res.mutable_diffuse_colors()[at];
        c.r = to_byte(added.colours[k].x);
        c.g = to_byte(added.colours[k].y);
        c.b = to_byte(added.colours[k].z);
      }
      if (!inserted.directions.empty() && res.has(sfl::Property::NormalInfoThetaPhi))
        res.mutable_column<sfl::Vec2f>(sfl::Property::NormalInfoThetaPhi)[at] = stored_angles(inserted.directions[k]);
      if (!inserted.uvs.empty() && res.has(sfl::Property::TextureUv))
        res.mutable_texture_uvs()[at] = {float(inserted.uvs[k].x), float(inserted.uvs[k].y)};
      if (!inserted.flags.empty() && res.has(sfl::Property::Flags)) res.mutable_flags()[at] = inserted.flags[k];
    }
    if (!codes.empty()) res.set_normal_codes(compression, std::move(codes));
  }
}

std::size_t inserted_surfel_count(const sfl::Scene& scene) {
  std::size_t n = 0;
  for_each_resolution(scene, [&](const sfl::SurfelSet& set, std::size_t) {
    for (const std::uint32_t f : set.default_resolution().flags()) n += (f & kFlagsInserted) != 0 ? 1 : 0;
  });
  return n;
}

} // namespace levelset::surfels
