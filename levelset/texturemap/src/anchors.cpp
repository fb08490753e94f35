// Anchor JSON I/O and resolution of anchors to surfels.
#include "levelset/texturemap/anchors.h"
#include "anchors_project.h"
#include "levelset/base/error.h"

#include "levelset/base/atomic_file.h"
#include "levelset/surfels/file_gate.h"
#include "levelset/surfels/neighbor_query.h"

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdint>
#include <limits>
#include <memory>
#include <sstream>

namespace levelset::texturemap {
namespace {

using nlohmann::json;

constexpr double kSameAnchorDirection = 1e-6; // radians; also the great circle's tolerance

std::string anchor_label(const std::string& source, std::size_t i) {
  return source + ": anchor " + std::to_string(i);
}

double number(const json& j, const std::string& where) {
  if (!j.is_number()) throw bad_input(where + ": expected a number, found " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw bad_input(where + ": number is not finite");
  return v;
}

void check_uv(const glm::dvec2& uv, const std::string& where) {
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) throw bad_input(where + ": uv is not finite");
  if (std::abs(uv.x) > kMaxAnchorUv || std::abs(uv.y) > kMaxAnchorUv) {
    std::ostringstream msg;
    msg << where << ": uv (" << uv.x << ", " << uv.y << ") outside [-" << kMaxAnchorUv << ", " << kMaxAnchorUv << "]";
    throw bad_input(msg.str());
  }
}

Anchor parse_one(const json& j, const std::string& where) {
  if (!j.is_object()) throw bad_input(where + ": expected an object");
  Anchor a;
  const bool has_surfel = j.contains("surfel");
  const bool has_position = j.contains("position");
  if (has_surfel == has_position) throw bad_input(where + ": needs exactly one of \"surfel\" or \"position\"");
  if (has_surfel) {
    const json& s = j.at("surfel");
    if (!s.is_number_integer() || s.get<long long>() < 0)
      throw bad_input(where + ": \"surfel\" must be a non-negative integer");
    a.surfel = std::size_t(s.get<unsigned long long>());
  } else {
    const json& p = j.at("position");
    if (!p.is_array() || p.size() != 3) throw bad_input(where + ": \"position\" must be [x, y, z]");
    a.position = Vec3(number(p[0], where + ".position"), number(p[1], where + ".position"),
                      number(p[2], where + ".position"));
  }
  if (j.contains("texture")) {
    const json& t = j.at("texture");
    if (!t.is_number_integer()) throw bad_input(where + ": \"texture\" must be an integer");
    const long long id = t.get<long long>();
    if (id < 0 || id >= kMaxTextures)
      throw bad_input(where + ": texture ID " + std::to_string(id) + " outside 0-7");
    a.texture = int(id);
  }
  if (!j.contains("uv")) throw bad_input(where + ": missing \"uv\"");
  const json& uv = j.at("uv");
  if (!uv.is_array() || uv.size() != 2) throw bad_input(where + ": \"uv\" must be [u, v]");
  a.uv = {number(uv[0], where + ".uv"), number(uv[1], where + ".uv")};
  check_uv(a.uv, where);
  return a;
}

} // namespace

AnchorSet parse_anchors(std::string_view text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw bad_input(source + ": invalid JSON: " + e.what());
  }
  const json* list = &doc;
  if (doc.is_object()) {
    if (doc.contains("version") && (!doc["version"].is_number_integer() || doc["version"].get<int>() != 1))
      throw bad_input(source + ": unsupported anchor file version (expected 1)");
    if (!doc.contains("anchors")) throw bad_input(source + ": missing \"anchors\" array");
    list = &doc["anchors"];
  }
  if (!list->is_array()) throw bad_input(source + ": \"anchors\" must be an array");
  AnchorSet set;
  if (doc.is_object()) detail::read_project_keys(doc, source, set);
  for (std::size_t i = 0; i < list->size(); ++i) set.anchors.push_back(parse_one((*list)[i], anchor_label(source, i)));
  return set;
}

AnchorSet read_anchors(const std::string& path) {
  // An anchor file is small: a bound of 256 MiB keeps a wrong file name from filling the memory.
  AnchorSet set = parse_anchors(surfels::read_input_file(path, std::uint64_t(256) << 20), path);
  detail::texture_paths_from_folder(set, std::filesystem::path(path).parent_path());
  return set;
}

std::string anchors_to_json(const AnchorSet& anchors) {
  json list = json::array();
  for (const Anchor& a : anchors.anchors) {
    json j;
    if (a.surfel) j["surfel"] = *a.surfel;
    else if (a.position) j["position"] = {a.position->x, a.position->y, a.position->z};
    j["texture"] = a.texture;
    j["uv"] = {a.uv.x, a.uv.y};
    list.push_back(std::move(j));
  }
  json doc;
  doc["version"] = 1;
  doc["anchors"] = std::move(list);
  detail::write_project_keys(anchors, doc);
  return doc.dump(2) + "\n";
}

void write_anchors(const AnchorSet& anchors, const std::string& path) {
  AnchorSet stored = anchors;
  detail::texture_paths_to_folder(stored, std::filesystem::path(path).parent_path());
  write_file_atomically(path, anchors_to_json(stored));
}

std::vector<ResolvedAnchor> resolve_anchors(const AnchorSet& anchors, const std::vector<Vec3>& positions,
                                            const AnchorResolveOptions& options) {
  std::vector<ResolvedAnchor> out;
  out.reserve(anchors.anchors.size());
  std::unique_ptr<surfels::NeighborQuery> tree;
  double max_snap = options.max_snap_distance;
  for (std::size_t i = 0; i < anchors.anchors.size(); ++i) {
    const Anchor& a = anchors.anchors[i];
    const std::string where = "anchor " + std::to_string(i);
    if (a.texture < 0 || a.texture >= kMaxTextures)
      throw bad_input(where + ": texture ID " + std::to_string(a.texture) + " outside 0-7");
    check_uv(a.uv, where);
    ResolvedAnchor r;
    r.texture = a.texture;
    r.uv = a.uv;
    if (a.surfel) {
      if (*a.surfel >= positions.size())
        throw bad_input(where + ": surfel " + std::to_string(*a.surfel) + " out of range (model has " +
                          std::to_string(positions.size()) + " surfels)");
      r.surfel = *a.surfel;
    } else if (a.position) {
      if (positions.empty()) throw bad_input(where + ": the model has no surfels");
      if (!tree) {
        tree = std::make_unique<surfels::NeighborQuery>(std::span<const Vec3>(positions));
        if (max_snap <= 0.0) { // automatic: 4x the median nearest-neighbour spacing (sampled)
          std::vector<double> spacing;
          const std::size_t step = std::max<std::size_t>(1, positions.size() / 2000);
          for (std::size_t s = 0; s < positions.size(); s += step) {
            const auto nn = tree->knn(positions[s], 2);
            if (nn.size() == 2) spacing.push_back(std::sqrt(nn[1].distance_squared));
          }
          if (spacing.empty()) {
            max_snap = std::numeric_limits<double>::infinity();
          } else {
            std::nth_element(spacing.begin(), spacing.begin() + std::ptrdiff_t(spacing.size() / 2), spacing.end());
            max_snap = 4.0 * spacing[spacing.size() / 2];
          }
        }
      }
      const std::size_t nearest = tree->nearest(*a.position);
      const double dist = glm::length(positions[nearest] - *a.position);
      if (!(dist <= max_snap)) {
        std::ostringstream msg;
        msg << where << ": position (" << a.position->x << ", " << a.position->y << ", " << a.position->z
            << ") is on no surfel (nearest surfel " << nearest << " is " << dist << " away, limit " << max_snap
            << ")";
        throw bad_input(msg.str());
      }
      r.surfel = nearest;
    } else {
      throw bad_input(where + ": names no surfel");
    }
    out.push_back(r);
  }
  return out;
}

std::optional<std::pair<std::size_t, std::size_t>> coincident_anchor_directions(const std::vector<Vec3>& directions) {
  if (directions.size() < 2) return std::nullopt;
  const surfels::NeighborQuery tree{std::span<const Vec3>(directions)};
  std::vector<surfels::Neighbor> nn;
  std::optional<std::pair<std::size_t, std::size_t>> first;
  for (std::size_t k = 0; k < directions.size(); ++k) {
    tree.knn(directions[k], 2, nn);
    for (const surfels::Neighbor& nb : nn)
      if (nb.index != k && std::sqrt(nb.distance_squared) < kSameAnchorDirection) {
        const std::pair<std::size_t, std::size_t> pair{std::min(k, nb.index), std::max(k, nb.index)};
        if (!first || pair < *first) first = pair;
      }
  }
  return first;
}

void check_anchor_layout(const std::vector<ResolvedAnchor>& anchors, const std::vector<Vec3>& directions) {
  auto name = [](std::size_t i) { return "anchor " + std::to_string(i); };
  for (const ResolvedAnchor& a : anchors)
    if (a.surfel >= directions.size())
      throw bad_input("anchor on surfel " + std::to_string(a.surfel) + " out of range (" +
                      std::to_string(directions.size()) + " surfels)");
  for (int id = 0; id < kMaxTextures; ++id) {
    std::vector<std::size_t> members; // anchor indices of this texture
    for (std::size_t i = 0; i < anchors.size(); ++i)
      if (anchors[i].texture == id) members.push_back(i);
    if (members.size() < 2) continue;
    const std::string texture = "texture " + std::to_string(id) + ": ";
    std::vector<std::size_t> by_surfel = members;
    std::sort(by_surfel.begin(), by_surfel.end(), [&](std::size_t a, std::size_t b) {
      return anchors[a].surfel != anchors[b].surfel ? anchors[a].surfel < anchors[b].surfel : a < b;
    });
    for (std::size_t k = 1; k < by_surfel.size(); ++k)
      if (anchors[by_surfel[k]].surfel == anchors[by_surfel[k - 1]].surfel)
        throw bad_input(texture + name(by_surfel[k - 1]) + " and " + name(by_surfel[k]) + " are on one surfel (" +
                        std::to_string(anchors[by_surfel[k]].surfel) + ")");
    std::vector<Vec3> dirs;
    for (const std::size_t i : members) {
      const Vec3 d = directions[anchors[i].surfel];
      const double len = glm::length(d);
      if (!(len > 0.0) || !std::isfinite(len))
        throw bad_input(texture + name(i) + ": its surfel " + std::to_string(anchors[i].surfel) +
                        " has no valid sphere direction");
      dirs.push_back(d / len);
    }
    if (const auto pair = coincident_anchor_directions(dirs))
      throw bad_input(texture + name(members[pair->first]) + " and " + name(members[pair->second]) +
                      " sit at one place on the sphere");
    if (dirs.size() < 3) continue;
    // The plane through the centre, the first anchor and the one farthest from its line.
    std::size_t far = 1;
    for (std::size_t k = 2; k < dirs.size(); ++k)
      if (glm::length(glm::cross(dirs[0], dirs[k])) > glm::length(glm::cross(dirs[0], dirs[far]))) far = k;
    const Vec3 axis = glm::cross(dirs[0], dirs[far]);
    bool on_circle = true;
    if (glm::length(axis) > kSameAnchorDirection) {
      const Vec3 n = glm::normalize(axis);
      for (const Vec3& d : dirs) on_circle = on_circle && std::abs(glm::dot(n, d)) < kSameAnchorDirection;
    }
    if (on_circle)
      throw bad_input(texture + "all " + std::to_string(dirs.size()) + " anchors (" + name(members.front()) + " to " +
                      name(members.back()) + ") lie on one great circle of the sphere: they span no patch");
  }
}

} // namespace levelset::texturemap
