// Spherical Delaunay triangulation of anchors (Qhull convex hull) and per-surfel mapping.
#include "levelset/texturemap/texture_mapper.h"
#include "levelset/base/error.h"

#include "levelset/surfels/neighbor_query.h"
#include "levelset/base/parallel.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

namespace levelset::texturemap {
namespace {

double det3(const Vec3& a, const Vec3& b, const Vec3& c) { return glm::dot(a, glm::cross(b, c)); }

constexpr double kInsideTolerance = 1e-12;

/// Owns a Qhull run; frees Qhull's memory on every path.
class QhullRun {
public:
  QhullRun() {
    err_ = std::tmpfile(); // Qhull reports to a FILE*; the library must not print
    qh_zero(&qh_, err_);
  }
  ~QhullRun() {
    qh_freeqhull(&qh_, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(&qh_, &curlong, &totlong);
    if (err_ != nullptr) std::fclose(err_);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;
  int run(std::vector<coordT>& points, int count) {
    char flags[] = "qhull Qt";
    return qh_new_qhull(&qh_, 3, count, points.data(), False, flags, nullptr, err_);
  }
  qhT* qh() { return &qh_; }

private:
  qhT qh_{};
  std::FILE* err_ = nullptr;
};

} // namespace

AnchorTriangulation::AnchorTriangulation(std::vector<Vec3> directions, std::vector<Vec2> uvs,
                                         std::vector<double> distances)
    : directions_(std::move(directions)), uvs_(std::move(uvs)), distances_(std::move(distances)) {
  const std::size_t n = directions_.size();
  if (uvs_.size() != n) throw bad_input("anchor triangulation: directions and uvs differ in size");
  if (distances_.empty()) distances_.assign(n, 1.0);
  if (distances_.size() != n) throw bad_input("anchor triangulation: directions and distances differ in size");
  for (double& r : distances_)
    if (!(r > 0.0) || !std::isfinite(r)) r = 1.0; // an anchor at the centre: no perspective weight
  if (n < 3) throw bad_input("needs at least 3 anchors, has " + std::to_string(n));
  for (Vec3& d : directions_) {
    const double len = glm::length(d);
    if (!(len > 0.0) || !std::isfinite(len)) throw bad_input("anchor with a zero or invalid sphere direction");
    d /= len;
  }
  if (const auto pair = coincident_anchor_directions(directions_))
    throw bad_input("anchors " + std::to_string(pair->first) + " and " + std::to_string(pair->second) +
                    " sit at the same place on the sphere");

  // Hull of the unit vectors plus the origin; facets touching the origin are not triangles
  // of the spherical Delaunay triangulation (they close the hull of a hemisphere's points).
  std::vector<coordT> coords;
  coords.reserve(3 * (n + 1));
  for (const Vec3& d : directions_) coords.insert(coords.end(), {d.x, d.y, d.z});
  coords.insert(coords.end(), {0.0, 0.0, 0.0});
  QhullRun hull;
  if (hull.run(coords, int(n + 1)) != 0)
    throw bad_input("the " + std::to_string(n) + " anchors are degenerate (all on one great circle?)");
  qhT* qh = hull.qh();
  facetT* facet = nullptr;
  vertexT* vertex = nullptr;
  vertexT** vertexp = nullptr;
  FORALLfacets {
    std::array<std::size_t, 3> corner{};
    int count = 0;
    bool touches_origin = false;
    FOREACHvertex_(facet->vertices) {
      const auto id = std::size_t(qh_pointid(qh, vertex->point));
      if (id == n) touches_origin = true;
      if (count < 3) corner[std::size_t(count)] = id;
      ++count;
    }
    if (touches_origin || count != 3) continue;
    const Vec3 &a = directions_[corner[0]], &b = directions_[corner[1]], &c = directions_[corner[2]];
    if (det3(a, b, c) < 0.0) std::swap(corner[1], corner[2]); // counter-clockwise seen from outside
    triangles_.push_back(corner);
  }
  if (triangles_.empty()) throw bad_input("the anchors span no spherical triangle");
  for (const auto& t : triangles_) {
    const Vec3 axis = glm::normalize(directions_[t[0]] + directions_[t[1]] + directions_[t[2]]);
    double cos_r = 1.0;
    for (std::size_t k : t) cos_r = std::min(cos_r, glm::dot(axis, directions_[k]));
    cap_axis_.push_back(axis);
    cap_cos_.push_back(cos_r - 1e-9);
  }
}

std::optional<AnchorTriangulation::Hit> AnchorTriangulation::locate(const Vec3& d) const {
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    const double len = glm::length(d);
    if (glm::dot(cap_axis_[t], d) < cap_cos_[t] * len) continue;
    const Vec3 &a = directions_[triangles_[t][0]], &b = directions_[triangles_[t][1]],
               &c = directions_[triangles_[t][2]];
    const double wa = det3(d, b, c), wb = det3(a, d, c), wc = det3(a, b, d);
    const double tol = -kInsideTolerance * len;
    if (wa < tol || wb < tol || wc < tol) continue;
    const Vec3 w = glm::max(Vec3(wa, wb, wc), Vec3(0.0)) /
                   Vec3(distances_[triangles_[t][0]], distances_[triangles_[t][1]], distances_[triangles_[t][2]]);
    const double sum = w.x + w.y + w.z;
    if (!(sum > 0.0)) continue;
    Hit hit;
    hit.triangle = t;
    hit.barycentric = w / sum;
    return hit;
  }
  return std::nullopt;
}

Vec2 AnchorTriangulation::interpolate(const Hit& hit) const {
  const auto& t = triangles_[hit.triangle];
  return hit.barycentric.x * uvs_[t[0]] + hit.barycentric.y * uvs_[t[1]] + hit.barycentric.z * uvs_[t[2]];
}

std::optional<AnchorTriangulation> texture_triangulation(const spheremap::Parameterization& param,
                                                         const std::vector<ResolvedAnchor>& anchors,
                                                         const std::vector<Vec3>* positions, int texture) {
  const std::size_t n = param.size();
  std::vector<Vec3> dirs;
  std::vector<Vec2> uvs;
  std::vector<double> distances;
  for (const ResolvedAnchor& a : anchors) {
    if (a.texture != texture) continue;
    if (a.surfel >= n)
      throw bad_input("anchor on surfel " + std::to_string(a.surfel) + " out of range (" + std::to_string(n) +
                      " surfels)");
    dirs.push_back(param.directions[a.surfel]);
    uvs.push_back(a.uv);
    if (positions != nullptr) distances.push_back(glm::length((*positions)[a.surfel] - param.frame.center));
  }
  if (dirs.empty()) return std::nullopt;
  if (dirs.size() < 3)
    throw bad_input("texture " + std::to_string(texture) + " has " + std::to_string(dirs.size()) +
                    " anchor(s); a patch needs at least 3");
  try {
    return AnchorTriangulation(std::move(dirs), std::move(uvs), std::move(distances));
  } catch (const Error& e) {
    throw bad_input("texture " + std::to_string(texture) + ": " + e.message());
  }
}

SurfelMapping map_coordinates(const spheremap::Parameterization& param, const std::vector<ResolvedAnchor>& anchors,
                              const std::vector<Vec3>* positions, Interrupter* interrupter) {
  const std::size_t n = param.size();
  if (positions != nullptr && positions->size() != n)
    throw usage_error("map_coordinates: positions differ in size from the parameterization");
  if (interrupter != nullptr) interrupter->start("anchor mapping");
  SurfelMapping m;
  m.texture.assign(n, 0);
  m.uv.resize(n);
  m.anchored.assign(n, 0);
  parallel_for(0, std::int64_t(n), 4096, [&](std::int64_t i) { m.uv[std::size_t(i)] = param.default_uv(std::size_t(i)); });

  for (int id = 0; id < kMaxTextures; ++id) { // ascending: the higher ID overwrites
    const std::optional<AnchorTriangulation> tri = texture_triangulation(param, anchors, positions, id);
    if (!tri) continue;
    const std::int64_t block = 16384;
    for (std::int64_t begin = 0; begin < std::int64_t(n); begin += block) {
      check_interrupt(interrupter, 100.0 * (double(id) + double(begin) / double(n)) / kMaxTextures);
      const std::int64_t end = std::min<std::int64_t>(std::int64_t(n), begin + block);
      parallel_for(begin, end, 256, [&](std::int64_t i) {
        const auto s = std::size_t(i);
        if (const auto hit = tri->locate(param.directions[s])) {
          m.texture[s] = std::uint8_t(id);
          m.uv[s] = tri->interpolate(*hit);
          m.anchored[s] = 1;
        }
      });
    }
  }
  for (std::uint8_t t : m.texture) ++m.per_texture[t];
  if (interrupter != nullptr) interrupter->end();
  return m;
}

std::vector<Vec2> texture_footprints(const std::vector<Vec3>& positions, const std::vector<double>& radii,
                                     const SurfelMapping& mapping, int neighbours) {
  const std::size_t n = positions.size();
  if (mapping.uv.size() != n || radii.size() != n)
    throw usage_error("texture_footprints: positions, radii and mapping differ in size");
  std::vector<Vec2> out(n, Vec2(0.0));
  if (n < 2) return out;
  const surfels::NeighborQuery tree{std::span<const Vec3>(positions)};
  const std::size_t k = std::size_t(std::max(neighbours, 1)) + 1;
  parallel_for(0, std::int64_t(n), 512, [&](std::int64_t ii) {
    const auto i = std::size_t(ii);
    std::vector<surfels::Neighbor> nn;
    tree.knn(positions[i], k, nn);
    std::vector<double> su, sv;
    for (const surfels::Neighbor& nb : nn) {
      if (nb.index == i || mapping.texture[nb.index] != mapping.texture[i]) continue;
      const double dx = std::sqrt(nb.distance_squared);
      if (!(dx > 0.0)) continue;
      double du = std::abs(mapping.uv[nb.index].x - mapping.uv[i].x);
      double dv = std::abs(mapping.uv[nb.index].y - mapping.uv[i].y);
      du = std::min(du, std::abs(1.0 - du)); // seam-aware (repeat)
      dv = std::min(dv, std::abs(1.0 - dv));
      su.push_back(du / dx);
      sv.push_back(dv / dx);
    }
    if (su.empty()) return;
    auto median = [](std::vector<double>& v) {
      std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    out[i] = Vec2(radii[i] * median(su), radii[i] * median(sv));
  });
  return out;
}

std::vector<glm::dvec3> lookup_colours(const SurfelMapping& mapping, const TextureSet& textures,
                                       const std::vector<Vec2>& footprints, const std::vector<glm::dvec3>& fallback,
                                       Interrupter* interrupter) {
  const std::size_t n = mapping.uv.size();
  if (!footprints.empty() && footprints.size() != n)
    throw usage_error("lookup_colours: footprints differ in size from the mapping");
  if (!fallback.empty() && fallback.size() != n)
    throw usage_error("lookup_colours: fallback colours differ in size from the mapping");
  if (interrupter != nullptr) interrupter->start("texture lookup");
  std::vector<glm::dvec3> out(n, glm::dvec3(0.5));
  std::mutex error_mutex;
  std::string error;
  const std::int64_t block = 16384;
  for (std::int64_t begin = 0; begin < std::int64_t(n); begin += block) {
    check_interrupt(interrupter, 100.0 * double(begin) / double(std::max<std::size_t>(n, 1)));
    const std::int64_t end = std::min<std::int64_t>(std::int64_t(n), begin + block);
    parallel_for(begin, end, 256, [&](std::int64_t ii) {
      const auto i = std::size_t(ii);
      const int id = mapping.texture[i];
      if (textures.has(id)) {
        try { // never let an exception escape a parallel region
          out[i] = textures.sample(id, mapping.uv[i], footprints.empty() ? Vec2(0.0) : footprints[i]);
        } catch (const std::exception& e) {
          const std::lock_guard lock(error_mutex);
          if (error.empty()) error = e.what();
        }
      } else if (!fallback.empty()) {
        out[i] = fallback[i];
      }
    });
    if (!error.empty()) throw bad_input(error);
  }
  if (interrupter != nullptr) interrupter->end();
  return out;
}

} // namespace levelset::texturemap
