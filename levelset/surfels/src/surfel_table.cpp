#include "levelset/surfels/surfel_table.h"

#include "levelset/base/error.h"
#include "levelset/surfels/sfl_bridge.h"

#include <cmath>
#include <string>

namespace levelset::surfels {
namespace {

bool has_transform(const sfl::SurfelSet& set) { return set.transform_or_identity() != sfl::kIdentity; }

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check_optional_size(std::size_t have, std::size_t n, const char* what) {
  if (have != 0 && have != n)
    throw bad_input(std::string("surfel table: ") + std::to_string(have) + " " + what + " for " + std::to_string(n) +
                    " surfels");
}

/// Calls fn(set, resolution, first surfel index) for every non-empty default resolution, the
/// surfels cloud_from_scene() reads, in its order.
template <typename Fn>
void for_each_surfel_block(const sfl::Scene& scene, Fn&& fn) {
  std::size_t first = 0;
  for (const sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty() || set.default_resolution().empty()) continue;
    fn(set, set.default_resolution(), first);
    first += set.default_resolution().size();
  }
}

} // namespace

void SurfelTable::validate() const {
  const std::size_t n = size();
  if (normals.size() != n || radii.size() != n)
    throw bad_input("surfel table: " + std::to_string(n) + " positions, " + std::to_string(normals.size()) +
                    " normals, " + std::to_string(radii.size()) + " radii");
  check_optional_size(colours.size(), n, "colours");
  check_optional_size(uvs.size(), n, "texture coordinates");
  check_optional_size(theta_phi.size(), n, "parameterization angles");
  check_optional_size(flags.size(), n, "flags");
}

SurfelTable table_from_model(const LoadedModel& model) {
  const SurfelCloud& cloud = model.cloud;
  const std::size_t n = cloud.size();
  if (surfel_count(model.scene) != n)
    throw bad_input("the scene has " + std::to_string(surfel_count(model.scene)) + " surfels, the cloud " +
                    std::to_string(n));
  SurfelTable table;
  table.positions = cloud.positions;
  table.normals = cloud.normals;
  table.radii = cloud.radii;
  table.textures = model.textures;
  bool all_flags = true;
  for_each_surfel_block(model.scene, [&](const sfl::SurfelSet& set, const sfl::Resolution& res, std::size_t first) {
    // The cloud's positions and radii are the stored floats without a transform; its normals
    // are normalised, so the stored ones are taken.
    if (has_transform(set)) {
      table.double_precision = true;
    } else {
      const auto normals = res.normals();
      for (std::size_t i = 0; i < normals.size(); ++i)
        table.normals[first + i] = Vec3(normals[i].x, normals[i].y, normals[i].z);
    }
    all_flags = all_flags && res.has(sfl::Property::Flags);
  });
  if (!cloud.colours.empty()) {
    table.colours.reserve(n);
    for_each_surfel_block(model.scene, [&](const sfl::SurfelSet&, const sfl::Resolution& res, std::size_t) {
      for (const sfl::Rgba8& c : res.diffuse_colors()) table.colours.push_back({c.r, c.g, c.b, c.a});
    });
  }
  table.uvs = stored_texture_uvs(model.scene);
  if (has_directions(model.scene)) {
    table.theta_phi.reserve(n);
    for_each_surfel_block(model.scene, [&](const sfl::SurfelSet&, const sfl::Resolution& res, std::size_t) {
      for (const sfl::Vec2f& a : res.column<sfl::Vec2f>(sfl::Property::NormalInfoThetaPhi))
        table.theta_phi.emplace_back(a.x, a.y);
    });
  }
  if (all_flags) {
    table.flags.reserve(n);
    for_each_surfel_block(model.scene, [&](const sfl::SurfelSet&, const sfl::Resolution& res, std::size_t) {
      for (std::uint32_t f : res.flags()) table.flags.push_back(f);
    });
  }
  table.validate();
  return table;
}

LoadedModel model_from_table(const SurfelTable& table, const std::string& title) {
  table.validate();
  const std::size_t n = table.size();
  if (n == 0) throw bad_input("the model has no surfels");
  for (std::size_t i = 0; i < n; ++i)
    if (!finite(table.positions[i]) || !finite(table.normals[i]) || !std::isfinite(table.radii[i]))
      throw bad_input("position, normal or radius is not finite", {.surfel = i});
  bool alpha = false;
  for (const auto& c : table.colours) alpha = alpha || c[3] != 255;

  // Positions, normals and radii as an import stores them, then the other fields' columns.
  LoadedModel model;
  model.scene = scene_from_cloud({.positions = table.positions, .normals = table.normals, .radii = table.radii,
                                  .colours = {}},
                                 title);
  sfl::SurfelSet& set = model.scene.sets[0];
  sfl::PropertySet props = set.properties();
  if (!table.colours.empty()) {
    props.add(sfl::Property::DiffuseColor);
    props.set_color_model(alpha ? sfl::ColorModel::Rgba : sfl::ColorModel::Rgb);
  }
  if (!table.uvs.empty()) props.add(sfl::Property::TextureUv);
  if (!table.theta_phi.empty()) props.add(sfl::Property::NormalInfoThetaPhi);
  if (!table.flags.empty()) props.add(sfl::Property::Flags);
  set.set_properties(props);
  sfl::Resolution& res = set.mutable_default_resolution();
  if (!table.colours.empty()) {
    auto colours = res.mutable_diffuse_colors();
    for (std::size_t i = 0; i < n; ++i)
      colours[i] = {table.colours[i][0], table.colours[i][1], table.colours[i][2], table.colours[i][3]};
  }
  if (!table.uvs.empty()) {
    auto uvs = res.mutable_texture_uvs();
    for (std::size_t i = 0; i < n; ++i) uvs[i] = {float(table.uvs[i].x), float(table.uvs[i].y)};
  }
  if (!table.theta_phi.empty()) {
    auto angles = res.mutable_column<sfl::Vec2f>(sfl::Property::NormalInfoThetaPhi);
    for (std::size_t i = 0; i < n; ++i) angles[i] = {float(table.theta_phi[i].x), float(table.theta_phi[i].y)};
  }
  if (!table.flags.empty()) {
    auto flags = res.mutable_flags();
    for (std::size_t i = 0; i < n; ++i) flags[i] = table.flags[i];
  }
  model.cloud = cloud_from_scene(model.scene);
  model.textures = table.textures;
  return model;
}

} // namespace levelset::surfels
