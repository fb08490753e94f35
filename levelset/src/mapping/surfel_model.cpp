// SFL scene <-> flat surfel arrays, .xyzn reading, and the SFL extensions surfeltex writes.
#include "levelset/mapping/surfel_model.h"

#include "levelset/surfels/neighbor_query.h"
#include "levelset/base/parallel.h"

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace levelset::mapping {
namespace {

struct SetTransform {
  glm::dmat3 linear{1.0};
  glm::dmat3 normal{1.0};
  Vec3 translation{0.0};
};

SetTransform set_transform(const sfl::SurfelSet& set) {
  const sfl::Mat4f m = set.transform_or_identity();
  SetTransform t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t.linear[c][r] = m[std::size_t(r * 4 + c)]; // glm is column-major
  t.translation = Vec3(m[3], m[7], m[11]);
  const double det = glm::determinant(t.linear);
  t.normal = std::abs(det) > 1e-300 ? glm::transpose(glm::inverse(t.linear)) : glm::dmat3(1.0);
  return t;
}

Vec3 to_vec(const sfl::Vec3f& v) { return {v.x, v.y, v.z}; }

std::size_t scene_surfel_count(const sfl::Scene& scene) {
  std::size_t n = 0;
  for (const sfl::SurfelSet& set : scene.sets)
    if (!set.resolutions().empty()) n += set.default_resolution().size();
  return n;
}

void check_size(const sfl::Scene& scene, std::size_t n, const char* what) {
  const std::size_t have = scene_surfel_count(scene);
  if (have != n)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(n) + " surfels, the model " +
                                std::to_string(have));
}

/// The stored angles are the world frame's (+Z pole, +X at phi = 0); the frame's centre does
/// not enter the angles of a direction.
SphereFrame stored_frame() { return SphereFrame::from_axes(Vec3(0.0), {0, 0, 1}, {1, 0, 0}); }

sfl::Vec2f stored_angles(const SphereFrame& world, const Vec3& direction) {
  const Vec2 a = world.angles(direction);
  return {float(a.x), float(a.y)};
}

} // namespace

std::vector<double> estimate_radii(const std::vector<Vec3>& positions, int k) {
  std::vector<double> radii(positions.size(), 0.0);
  if (positions.size() < 2) {
    std::fill(radii.begin(), radii.end(), 1.0);
    return radii;
  }
  const NeighborQuery tree{std::span<const Vec3>(positions)};
  const std::size_t kk = std::min<std::size_t>(std::size_t(std::max(k, 1)) + 1, positions.size());
  parallel_for(0, std::int64_t(positions.size()), 1024, [&](std::int64_t i) {
    std::vector<Neighbor> nn;
    tree.knn(positions[std::size_t(i)], kk, nn);
    radii[std::size_t(i)] = nn.empty() ? 0.0 : 0.8 * std::sqrt(nn.back().distance_squared);
  });
  return radii;
}

SurfelModel surfels_from_scene(const sfl::Scene& scene) {
  SurfelModel model;
  bool all_coloured = true;
  for (std::size_t s = 0; s < scene.sets.size(); ++s) {
    const sfl::SurfelSet& set = scene.sets[s];
    if (set.resolutions().empty()) continue;
    const sfl::Resolution& res = set.default_resolution();
    if (res.empty()) continue;
    const std::string name = set.identifier_or_default(s);
    if (!res.has(sfl::Property::Position)) throw std::invalid_argument("surfel set " + name + " has no positions");
    if (!res.has(sfl::Property::Normal)) throw std::invalid_argument("surfel set " + name + " has no normals");
    const SetTransform t = set_transform(set);
    const auto p = res.positions();
    const auto n = res.normals();
    const auto r = res.radii();
    const auto c = res.diffuse_colors();
    all_coloured = all_coloured && !c.empty();
    for (std::size_t i = 0; i < res.size(); ++i) {
      model.positions.push_back(t.linear * to_vec(p[i]) + t.translation);
      Vec3 nn = t.normal * to_vec(n[i]);
      const double len = glm::length(nn);
      model.normals.push_back(len > 0.0 ? nn / len : Vec3(0, 0, 1));
      model.radii.push_back(r.empty() ? 0.0 : double(r[i]));
      if (!c.empty()) model.colours.emplace_back(c[i].r / 255.0, c[i].g / 255.0, c[i].b / 255.0);
    }
  }
  if (model.positions.empty()) throw std::invalid_argument("the model has no surfels");
  if (!all_coloured) model.colours.clear();
  if (std::all_of(model.radii.begin(), model.radii.end(), [](double v) { return !(v > 0.0); }))
    model.radii = estimate_radii(model.positions);
  return model;
}

sfl::Scene scene_from_surfels(const SurfelModel& model, const std::string& title) {
  const std::size_t n = model.size();
  if (model.normals.size() != n || (!model.radii.empty() && model.radii.size() != n) ||
      (!model.colours.empty() && model.colours.size() != n))
    throw std::invalid_argument("scene_from_surfels: arrays differ in size");
  sfl::PropertySet props({sfl::Property::Position, sfl::Property::Normal, sfl::Property::Radius});
  if (!model.colours.empty()) {
    props.add(sfl::Property::DiffuseColor);
    props.set_color_model(sfl::ColorModel::Rgb);
  }
  sfl::Scene scene = sfl::make_scene(props, n);
  scene.header.title = title;
  sfl::Resolution& res = scene.sets[0].mutable_default_resolution();
  auto p = res.mutable_positions();
  auto nn = res.mutable_normals();
  auto r = res.mutable_radii();
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = {float(model.positions[i].x), float(model.positions[i].y), float(model.positions[i].z)};
    nn[i] = {float(model.normals[i].x), float(model.normals[i].y), float(model.normals[i].z)};
    r[i] = model.radii.empty() ? 0.0f : float(model.radii[i]);
  }
  if (!model.colours.empty()) {
    auto c = res.mutable_diffuse_colors();
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3 v = glm::clamp(model.colours[i], 0.0, 1.0) * 255.0 + 0.5;
      c[i] = {std::uint8_t(v.x), std::uint8_t(v.y), std::uint8_t(v.z), 255};
    }
  }
  return scene;
}

SurfelModel read_xyzn(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  SurfelModel m;
  std::string line;
  std::size_t line_no = 0;
  bool any_radius = false, all_colour = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    std::istringstream ss(line);
    std::vector<double> v;
    double x = 0;
    while (ss >> x) v.push_back(x);
    if (!ss.eof()) throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": not a number");
    if (v.size() != 6 && v.size() != 7 && v.size() != 10)
      throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": expected 6, 7 or 10 columns, found " +
                               std::to_string(v.size()));
    for (double c : v)
      if (!std::isfinite(c)) throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": not finite");
    m.positions.emplace_back(v[0], v[1], v[2]);
    Vec3 n(v[3], v[4], v[5]);
    const double len = glm::length(n);
    if (!(len > 0.0)) throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": zero normal");
    m.normals.push_back(n / len);
    m.radii.push_back(v.size() >= 7 ? v[6] : 0.0);
    any_radius = any_radius || v.size() >= 7;
    if (v.size() == 10) m.colours.emplace_back(v[7] / 255.0, v[8] / 255.0, v[9] / 255.0);
    else all_colour = false;
  }
  if (m.positions.empty()) throw std::runtime_error(path + ": no surfels");
  if (!all_colour) m.colours.clear();
  if (!any_radius) m.radii = estimate_radii(m.positions);
  return m;
}

void store_parameterization(sfl::Scene& scene, const Parameterization& param) {
  check_size(scene, param.size(), "the parameterization");
  const SphereFrame world = stored_frame();
  std::size_t k = 0;
  for (sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty()) continue;
    if (!set.properties().has(sfl::Property::NormalInfoThetaPhi)) set.add_property(sfl::Property::NormalInfoThetaPhi);
    sfl::Resolution& res = set.mutable_default_resolution();
    auto tp = res.mutable_column<sfl::Vec2f>(sfl::Property::NormalInfoThetaPhi);
    for (std::size_t i = 0; i < res.size(); ++i, ++k) {
      tp[i] = stored_angles(world, param.directions[k]);
    }
  }
}

void round_to_stored(Parameterization& param) {
  // Through an array of the stored type: GCC 12's SLP vectorizer drops a double -> float ->
  // double round trip kept in registers (-O2 and up; clang keeps it).
  const SphereFrame world = stored_frame();
  std::vector<sfl::Vec2f> stored(param.size());
  for (std::size_t i = 0; i < stored.size(); ++i) stored[i] = stored_angles(world, param.directions[i]);
  for (std::size_t i = 0; i < stored.size(); ++i) param.directions[i] = world.direction({stored[i].x, stored[i].y});
}

bool has_parameterization(const sfl::Scene& scene) {
  bool any = false;
  for (const sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty() || set.default_resolution().empty()) continue;
    if (!set.default_resolution().has(sfl::Property::NormalInfoThetaPhi)) return false;
    any = true;
  }
  return any;
}

Parameterization load_parameterization(const sfl::Scene& scene, const SurfelModel& model,
                                       const ParameterizationOptions& options) {
  if (!has_parameterization(scene))
    throw std::invalid_argument("the model has no stored parameterization (NORMAL_INFO_THETA_PHI); "
                                "run `surfeltex parameterize` first");
  check_size(scene, model.size(), "the surfel array");
  const SphereFrame world = stored_frame();
  Parameterization p;
  p.projection = options.projection;
  p.layout = options.layout;
  for (const sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty()) continue;
    const sfl::Resolution& res = set.default_resolution();
    const auto tp = res.column<sfl::Vec2f>(sfl::Property::NormalInfoThetaPhi);
    for (std::size_t i = 0; i < res.size(); ++i) p.directions.push_back(world.direction({tp[i].x, tp[i].y}));
  }
  const Vec3 c = options.center.value_or(centroid(model.positions));
  auto axis = [&](std::optional<std::size_t> surfel, const Vec3& fallback, const char* what) {
    if (!surfel) return fallback;
    if (*surfel >= p.directions.size())
      throw std::invalid_argument(std::string(what) + " surfel " + std::to_string(*surfel) + " out of range");
    return p.directions[*surfel];
  };
  double radius = 0.0;
  for (const Vec3& x : model.positions) radius = std::max(radius, glm::length(x - c));
  p.frame = SphereFrame::from_axes(c, axis(options.pole_surfel, options.pole, "pole"),
                                   axis(options.zero_surfel, options.zero, "phi = 0"), radius);
  return p;
}

void store_mapping(sfl::Scene& scene, const SurfelMapping& mapping, const std::vector<glm::dvec3>& colours) {
  check_size(scene, mapping.uv.size(), "the mapping");
  if (colours.size() != mapping.uv.size()) throw std::invalid_argument("store_mapping: colours differ in size");
  std::size_t k = 0;
  for (sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty()) continue;
    sfl::PropertySet props = set.properties();
    props.add(sfl::Property::TextureUv);
    props.add(sfl::Property::Flags);
    if (!props.stores(sfl::Property::DiffuseColor)) {
      props.add(sfl::Property::DiffuseColor);
      if (props.color_model() == sfl::ColorModel::None || props.color_model() == sfl::ColorModel::Unsupported)
        props.set_color_model(sfl::ColorModel::Rgb);
    }
    if (!(props == set.properties())) set.set_properties(props);
    sfl::Resolution& res = set.mutable_default_resolution();
    auto uv = res.mutable_texture_uvs();
    auto flags = res.mutable_flags();
    auto col = res.mutable_diffuse_colors();
    for (std::size_t i = 0; i < res.size(); ++i, ++k) {
      uv[i] = {float(mapping.uv[k].x), float(mapping.uv[k].y)};
      flags[i] = (flags[i] & ~(kFlagsTextureMask | kFlagsMapped)) |
                 (std::uint32_t(mapping.texture[k]) << kFlagsTextureShift) | kFlagsMapped;
      const glm::dvec3 v = glm::clamp(colours[k], 0.0, 1.0) * 255.0 + 0.5;
      col[i].r = std::uint8_t(v.x);
      col[i].g = std::uint8_t(v.y);
      col[i].b = std::uint8_t(v.z);
    }
  }
}

} // namespace levelset::mapping
