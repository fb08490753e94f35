// The project keys of the anchor JSON: texture paths per ID and the options of `surfeltex run`
// under their long names, the choices spelt by the library's enum tables.
#include "anchors_project.h"

#include "levelset/base/error.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

namespace levelset::texturemap::detail {
namespace {

using nlohmann::json;
namespace sm = spheremap;

std::string key_label(const std::string& source, const std::string& key) {
  return source + ": \"options\".\"" + key + "\"";
}

Vec3 vector_value(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw bad_input(where + ": expected [x, y, z]");
  double v[3];
  for (std::size_t k = 0; k < 3; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>())) throw bad_input(where + ": expected finite numbers");
    v[k] = j[k].get<double>();
  }
  return {v[0], v[1], v[2]};
}

/// [x, y, z], or "auto" for the automatic axis (nullopt).
std::optional<Vec3> axis_value(const json& j, const std::string& where) {
  if (j.is_string() && j.get<std::string>() == "auto") return std::nullopt;
  if (!j.is_array()) throw bad_input(where + ": expected [x, y, z] or \"auto\"");
  return vector_value(j, where);
}

long long integer_value(const json& j, const std::string& where, long long low, long long high) {
  if (!j.is_number_integer()) throw bad_input(where + ": expected an integer");
  const long long v = j.get<long long>();
  if (v < low || v > high)
    throw bad_input(where + ": " + std::to_string(v) + " outside " + std::to_string(low) + ".." + std::to_string(high));
  return v;
}

bool flag_value(const json& j, const std::string& where) {
  if (!j.is_boolean()) throw bad_input(where + ": expected true or false");
  return j.get<bool>();
}

/// A choice by its spelling; the enum table's Usage error becomes bad input of this file.
template <typename Parse>
auto choice_value(const json& j, const std::string& where, Parse parse) {
  if (!j.is_string()) throw bad_input(where + ": expected a string");
  try {
    return parse(j.get<std::string>());
  } catch (const Error& e) {
    throw bad_input(where + ": " + e.what());
  }
}

const sm::SphereProjection kFallbacks[] = {sm::SphereProjection::Tutte, sm::SphereProjection::Hierarchical,
                                           sm::SphereProjection::Harmonic};
const char* const kFallbackKeys[] = {"no-tutte-fallback", "no-hierarchical-fallback", "no-harmonic-fallback"};

bool has_fallback(const sm::PipelineOptions& o, sm::SphereProjection p) {
  return std::find(o.fallbacks.begin(), o.fallbacks.end(), p) != o.fallbacks.end();
}

ProjectOptions read_options(const json& j, const std::string& source) {
  if (!j.is_object()) throw bad_input(source + ": \"options\" must be an object");
  ProjectOptions out;
  sm::PipelineOptions& o = out.pipeline;
  bool dropped[3] = {false, false, false};
  for (const auto& [key, value] : j.items()) {
    const std::string where = key_label(source, key);
    if (key == "first-evolution") o.first = choice_value(value, where, sm::first_evolution_from_string);
    else if (key == "projection") o.sphere.projection = choice_value(value, where, sm::projection_from_string);
    else if (key == "layout") o.sphere.layout = choice_value(value, where, sm::uv_layout_from_string);
    else if (key == "wrap") out.texture.wrap = choice_value(value, where, texture_wrap_from_string);
    else if (key == "filter") out.texture.filter = choice_value(value, where, texture_filter_from_string);
    else if (key == "pole") o.sphere.pole = axis_value(value, where);
    else if (key == "zero") o.sphere.zero = axis_value(value, where);
    else if (key == "center") o.sphere.center = vector_value(value, where);
    else if (key == "pole-surfel")
      o.sphere.pole_surfel = std::size_t(integer_value(value, where, 0, std::numeric_limits<long long>::max()));
    else if (key == "zero-surfel")
      o.sphere.zero_surfel = std::size_t(integer_value(value, where, 0, std::numeric_limits<long long>::max()));
    else if (key == "resolution") o.resolution = int(integer_value(value, where, -1, 4096));
    else if (key == "harmonic-resolution")
      o.sphere.harmonic.resolution = int(integer_value(value, where, 8, sm::HarmonicOptions::kMaxResolution));
    else if (key == "max-steps") o.max_steps = integer_value(value, where, 1, std::numeric_limits<long long>::max());
    else if (key == "threads") o.threads = int(integer_value(value, where, 0, 1024));
    else if (key == "no-repair") o.repair_folds = !flag_value(value, where);
    else {
      const auto* k = std::find(std::begin(kFallbackKeys), std::end(kFallbackKeys), key);
      if (k == std::end(kFallbackKeys)) throw bad_input(where + ": unknown option");
      dropped[k - std::begin(kFallbackKeys)] = flag_value(value, where);
    }
  }
  for (int k = 0; k < 3; ++k)
    if (dropped[k]) std::erase(o.fallbacks, kFallbacks[k]);
  return out;
}

json write_options(const ProjectOptions& options) {
  const sm::PipelineOptions& o = options.pipeline;
  auto vector = [](const Vec3& v) { return json::array({v.x, v.y, v.z}); };
  json j;
  j["first-evolution"] = sm::to_string(o.first);
  j["projection"] = sm::to_string(o.sphere.projection);
  auto axis = [&vector](const std::optional<Vec3>& v) { return v ? vector(*v) : json("auto"); };
  j["pole"] = axis(o.sphere.pole);
  j["zero"] = axis(o.sphere.zero);
  if (o.sphere.center) j["center"] = vector(*o.sphere.center);
  if (o.sphere.pole_surfel) j["pole-surfel"] = *o.sphere.pole_surfel;
  if (o.sphere.zero_surfel) j["zero-surfel"] = *o.sphere.zero_surfel;
  j["resolution"] = o.resolution;
  j["harmonic-resolution"] = o.sphere.harmonic.resolution;
  j["max-steps"] = o.max_steps;
  j["threads"] = o.threads;
  j["no-repair"] = !o.repair_folds;
  for (int k = 0; k < 3; ++k) j[kFallbackKeys[k]] = !has_fallback(o, kFallbacks[k]);
  j["layout"] = sm::to_string(o.sphere.layout);
  j["wrap"] = to_string(options.texture.wrap);
  j["filter"] = to_string(options.texture.filter);
  return j;
}

void rebase(AnchorSet& set, const std::function<std::filesystem::path(const std::filesystem::path&)>& change) {
  for (auto& [id, path] : set.textures) path = change(std::filesystem::path(path)).generic_string();
}

/// The texture ID an object key of the project file names ("0" to "7"). @throw Error (BadInput)
int texture_id_key(const std::string& key, const std::string& where) {
  if (key.size() != 1 || key[0] < '0' || key[0] >= char('0' + kMaxTextures))
    throw bad_input(where + ": texture ID outside 0-7");
  return key[0] - '0';
}

} // namespace

void read_project_keys(const json& doc, const std::string& source, AnchorSet& set) {
  if (doc.contains("textures")) {
    const json& t = doc.at("textures");
    if (!t.is_object()) throw bad_input(source + ": \"textures\" must be an object of ID: image");
    for (const auto& [key, value] : t.items()) {
      const std::string where = source + ": \"textures\".\"" + key + "\"";
      const int id = texture_id_key(key, where);
      if (!value.is_string() || value.get<std::string>().empty()) throw bad_input(where + ": expected an image path");
      set.textures[id] = value.get<std::string>();
    }
  }
  if (doc.contains("options")) set.options = read_options(doc.at("options"), source);
  if (doc.contains("patch_map")) {
    const json& m = doc.at("patch_map");
    if (!m.is_object()) throw bad_input(source + ": \"patch_map\" must be an object of ID: mode");
    for (const auto& [key, value] : m.items()) {
      const std::string where = source + ": \"patch_map\".\"" + key + "\"";
      set.patch_maps[texture_id_key(key, where)] = choice_value(value, where, patch_map_from_string);
    }
  }
}

void write_project_keys(const AnchorSet& set, json& doc) {
  if (!set.textures.empty()) {
    json t = json::object();
    for (const auto& [id, path] : set.textures) t[std::to_string(id)] = path;
    doc["textures"] = std::move(t);
  }
  if (set.options) doc["options"] = write_options(*set.options);
  if (!set.patch_maps.empty()) {
    json m = json::object();
    for (const auto& [id, mode] : set.patch_maps) m[std::to_string(id)] = to_string(mode);
    doc["patch_map"] = std::move(m);
  }
}

void texture_paths_from_folder(AnchorSet& set, const std::filesystem::path& folder) {
  rebase(set, [&folder](const std::filesystem::path& p) {
    return p.is_absolute() || folder.empty() ? p : (folder / p).lexically_normal();
  });
}

void texture_paths_to_folder(AnchorSet& set, const std::filesystem::path& folder) {
  const std::filesystem::path base = std::filesystem::absolute(folder.empty() ? "." : folder).lexically_normal();
  rebase(set, [&base](const std::filesystem::path& p) {
    return std::filesystem::absolute(p).lexically_normal().lexically_proximate(base);
  });
}

} // namespace levelset::texturemap::detail
