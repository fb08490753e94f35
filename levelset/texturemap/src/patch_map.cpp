// Anchored patches mapped along the surface: a least-squares conformal flattening of each
// patch's surfel graph, the anchors interpolated in it (see patch_map.h).
#include "levelset/texturemap/patch_map.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "levelset/surfelgraph/fans.h"
#include "levelset/surfelgraph/surfel_graph.h"
#include "levelset/surfels/neighbor_query.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>

namespace levelset::texturemap {
namespace {

using Triangle = std::array<std::uint32_t, 3>;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

/// Rings beyond the margin cut out with the patch: the cut's rim and its chords lie there.
constexpr int kBufferRings = 3;
/// Tries with a doubled neighbourhood where the patch reaches the cut's rim.
constexpr int kNeighbourhoodTries = 3;

double cross2(const Vec2& a, const Vec2& b) { return a.x * b.y - a.y * b.x; }

/// The patch's neighbourhood cut out of the model: its surfels (global indices), their
/// planar graph and the graph's triangles, counter-clockwise seen from outside.
struct Neighbourhood {
  std::vector<std::uint32_t> global;         ///< local -> global surfel index
  surfelgraph::SurfelGraph graph;
  std::vector<std::uint8_t> rim;             ///< local: on the rim of the cut
  std::vector<Triangle> triangles;           ///< local indices
  std::vector<std::array<double, 3>> sides;  ///< intrinsic lengths of (t0 t1, t1 t2, t2 t0)
};

double edge_length(const surfelgraph::SurfelGraph& g, std::uint32_t a, std::uint32_t b) {
  for (std::uint32_t k = g.offsets[a]; k < g.offsets[a + 1]; ++k)
    if (g.members[k] == b) return g.lengths[k];
  return -1.0;
}

/// Spacing of the patch's directions: the 90th percentile of nearest-neighbour
/// distances of (up to 2000) sampled patch surfels, so the cut grows with sparse sampling.
double direction_spacing(const surfels::NeighborQuery& tree, const std::vector<Vec3>& dirs) {
  std::vector<double> gaps;
  const std::size_t step = std::max<std::size_t>(1, dirs.size() / 2000);
  std::vector<surfels::Neighbor> nn;
  for (std::size_t k = 0; k < dirs.size(); k += step) {
    tree.knn(dirs[k], 2, nn);
    if (nn.size() == 2) gaps.push_back(std::sqrt(nn[1].distance_squared));
  }
  if (gaps.empty()) return 0.0;
  const auto p90 = gaps.begin() + std::ptrdiff_t(0.9 * double(gaps.size() - 1));
  std::nth_element(gaps.begin(), p90, gaps.end());
  return *p90;
}

/// Cuts out every surfel within `radius` (chord of unit directions) of a patch surfel's
/// direction and builds its graph. The largest face of the rotation system before
/// triangulation is the cut's rim (none when the cut is the whole model).
Neighbourhood cut_neighbourhood(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                const spheremap::Parameterization& param, const surfels::NeighborQuery& patch_tree,
                                double radius) {
  const std::size_t n = positions.size();
  std::vector<std::uint8_t> inside(n, 0);
  parallel_for(0, std::int64_t(n), 2048, [&](std::int64_t i) {
    std::array<surfels::Neighbor, 1> nn{};
    if (patch_tree.knn(param.directions[std::size_t(i)], nn) == 1 && nn[0].distance_squared <= radius * radius)
      inside[std::size_t(i)] = 1;
  });
  Neighbourhood h;
  std::vector<Vec3> p, nrm;
  for (std::size_t i = 0; i < n; ++i)
    if (inside[i]) {
      h.global.push_back(std::uint32_t(i));
      p.push_back(positions[i]);
      nrm.push_back(normals[i]);
    }
  const surfelgraph::SurfaceFans fans = surfelgraph::build_surface_fans(p, nrm);
  surfelgraph::SurfelGraphStats stats;
  h.graph = surfelgraph::planar_surfel_graph(fans, p, nrm, nullptr, stats);
  h.rim.assign(h.global.size(), 0);
  if (h.global.size() < n && !stats.polygons.empty())
    for (const std::uint32_t v : stats.polygons.front().rim) h.rim[v] = 1;
  return h;
}

/// The graph's triangles with every corner in `keep` (each face once, from its lowest corner).
void collect_triangles(Neighbourhood& h, const std::vector<std::uint8_t>& keep) {
  const surfelgraph::SurfelGraph& g = h.graph;
  for (std::uint32_t i = 0; i < g.size(); ++i) {
    const std::uint32_t d = g.degree(i);
    if (!keep[i] || d < 3) continue;
    for (std::uint32_t k = 0; k < d; ++k) {
      const std::uint32_t a = g.members[g.offsets[i] + k], b = g.members[g.offsets[i] + (k + 1) % d];
      if (a < i || b < i || !keep[a] || !keep[b]) continue;
      const double lab = edge_length(g, a, b);
      if (!(lab > 0.0)) continue; // no face (a, b) in the graph
      h.triangles.push_back({i, a, b});
      h.sides.push_back({g.lengths[g.offsets[i] + k], lab, g.lengths[g.offsets[i] + (k + 1) % d]});
    }
  }
}

/// Least-squares conformal map of the triangles (local vertex indices < count) with vertices
/// `pin_a` and `pin_b` fixed at (0, 0) and (distance, 0). Empty if the solve fails.
std::vector<Vec2> conformal_flattening(const Neighbourhood& h, std::size_t count, std::uint32_t pin_a,
                                       std::uint32_t pin_b, double distance) {
  // Unknowns: u then v of every vertex but the pins; column of (vertex, coordinate).
  std::vector<std::int64_t> column(2 * count, -1);
  std::int64_t free = 0;
  for (std::size_t c = 0; c < 2; ++c)
    for (std::size_t v = 0; v < count; ++v)
      if (v != pin_a && v != pin_b) column[c * count + v] = free++;
  const Vec2 pinned_a(0.0), pinned_b(distance, 0.0);
  auto pinned = [&](std::uint32_t v, std::size_t c) { return (v == pin_a ? pinned_a : pinned_b)[int(c)]; };

  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> rhs;
  entries.reserve(12 * h.triangles.size());
  rhs.reserve(2 * h.triangles.size());
  std::int64_t row = 0;
  for (std::size_t t = 0; t < h.triangles.size(); ++t) {
    const auto& tri = h.triangles[t];
    const double l01 = h.sides[t][0], l12 = h.sides[t][1], l20 = h.sides[t][2];
    const double x2 = (l01 * l01 + l20 * l20 - l12 * l12) / (2.0 * l01);
    const double y2 = std::sqrt(std::max(l20 * l20 - x2 * x2, 0.0));
    const Vec2 p[3] = {{0.0, 0.0}, {l01, 0.0}, {x2, y2}};
    const double area = 0.5 * cross2(p[1] - p[0], p[2] - p[0]);
    if (!(area > 1e-12 * l01 * l01)) continue; // flat triangle: no shape to keep
    // Gradients of the corners' hat functions: the opposite side turned a quarter, / 2A.
    Vec2 grad[3];
    for (int k = 0; k < 3; ++k) {
      const Vec2 side = p[(k + 2) % 3] - p[(k + 1) % 3];
      grad[k] = Vec2(-side.y, side.x) / (2.0 * area);
    }
    // Cauchy-Riemann residuals, weighted by sqrt(area): u_x - v_y and u_y + v_x.
    const double w = std::sqrt(area);
    for (int r = 0; r < 2; ++r) {
      double b = 0.0;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = tri[std::size_t(k)];
        const double cu = w * (r == 0 ? grad[k].x : grad[k].y);  // coefficient of u_v
        const double cv = w * (r == 0 ? -grad[k].y : grad[k].x); // coefficient of v_v
        for (std::size_t c = 0; c < 2; ++c) {
          const double coefficient = c == 0 ? cu : cv;
          const std::int64_t col = column[c * count + v];
          if (col >= 0) entries.emplace_back(Eigen::Index(row), Eigen::Index(col), coefficient);
          else b -= coefficient * pinned(v, c);
        }
      }
      rhs.push_back(b);
      ++row;
    }
  }
  Eigen::SparseMatrix<double> m{Eigen::Index{row}, Eigen::Index{free}};
  m.setFromTriplets(entries.begin(), entries.end());
  const Eigen::Map<const Eigen::VectorXd> b(rhs.data(), Eigen::Index(rhs.size()));
  const Eigen::SparseMatrix<double> normal = m.transpose() * m;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(normal);
  if (solver.info() != Eigen::Success) return {};
  const Eigen::VectorXd x = solver.solve(m.transpose() * b);
  if (solver.info() != Eigen::Success) return {};
  std::vector<Vec2> out(count);
  for (std::size_t v = 0; v < count; ++v) {
    for (std::size_t c = 0; c < 2; ++c) {
      const std::int64_t col = column[c * count + v];
      out[v][int(c)] = col >= 0 ? x[Eigen::Index(col)] : pinned(std::uint32_t(v), c);
    }
    if (!std::isfinite(out[v].x) || !std::isfinite(out[v].y)) return {};
  }
  return out;
}

/// Barycentric coordinates of p in the planar triangle (a, b, c); none if it is degenerate.
std::optional<Vec3> barycentric(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double area = cross2(b - a, c - a);
  if (!(std::abs(area) > 0.0)) return std::nullopt;
  const double wb = cross2(p - a, c - a) / area, wc = cross2(b - a, p - a) / area;
  return Vec3(1.0 - wb - wc, wb, wc);
}

struct SurfacePatch {
  std::string failure;      ///< why there is none
  std::vector<Vec2> uv;     ///< per patch surfel (order of `patch`)
  std::size_t margin = 0;
};

/// Everything of one texture's patch: the members (global indices) and its anchors.
struct Patch {
  int texture = 0;
  std::vector<std::uint32_t> surfels;
  std::vector<std::size_t> anchor_surfels; ///< in the order of the triangulation's anchors
  const AnchorTriangulation* triangulation = nullptr;
};

SurfacePatch flatten_patch(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                           const spheremap::Parameterization& param, const Patch& patch, int margin_rings,
                           Neighbourhood& h) {
  SurfacePatch out;
  std::vector<Vec3> dirs;
  for (const std::uint32_t s : patch.surfels) dirs.push_back(param.directions[s]);
  const surfels::NeighborQuery tree{std::span<const Vec3>(dirs)};
  const double spacing = direction_spacing(tree, dirs);
  if (!(spacing > 0.0)) {
    out.failure = "the patch has too few surfels to flatten";
    return out;
  }
  double radius = spacing * double(margin_rings + kBufferRings + 1);
  std::vector<std::uint32_t> local;      // global -> local, kNone outside the cut
  std::vector<std::uint8_t> keep;        // local: patch or margin
  std::vector<std::uint32_t> vertex_of;  // local -> flattening vertex
  for (int attempt = 0;; ++attempt) {
    h = cut_neighbourhood(positions, normals, param, tree, radius);
    if (h.global.size() == positions.size() && std::find(h.rim.begin(), h.rim.end(), 1) == h.rim.end()) {
      out.failure = "the patch and its margin cover the whole surface";
      return out;
    }
    local.assign(positions.size(), kNone);
    for (std::uint32_t l = 0; l < h.global.size(); ++l) local[h.global[l]] = l;
    // Rings round the patch, by breadth-first search over the graph, never onto the rim.
    std::vector<int> ring(h.global.size(), -1);
    std::deque<std::uint32_t> queue;
    bool on_rim = false;
    for (const std::uint32_t s : patch.surfels) {
      const std::uint32_t l = local[s];
      on_rim = on_rim || h.rim[l] != 0;
      ring[l] = 0;
      queue.push_back(l);
    }
    while (!queue.empty()) {
      const std::uint32_t v = queue.front();
      queue.pop_front();
      if (ring[v] >= margin_rings) continue;
      for (std::uint32_t k = h.graph.offsets[v]; k < h.graph.offsets[v + 1]; ++k) {
        const std::uint32_t w = h.graph.members[k];
        if (ring[w] >= 0 || h.rim[w]) continue;
        ring[w] = ring[v] + 1;
        queue.push_back(w);
      }
    }
    if (!on_rim) {
      keep.assign(h.global.size(), 0);
      for (std::uint32_t l = 0; l < ring.size(); ++l) keep[l] = ring[l] >= 0 ? 1 : 0;
      break;
    }
    if (attempt + 1 == kNeighbourhoodTries || h.global.size() == positions.size()) {
      out.failure = "the patch reaches the border of the surface around it (an open surface?)";
      return out;
    }
    radius *= 2.0;
  }
  collect_triangles(h, keep);
  // Flattening vertices: the corners of the kept triangles.
  vertex_of.assign(h.global.size(), kNone);
  std::size_t count = 0;
  for (auto& t : h.triangles)
    for (std::uint32_t& v : t) {
      if (vertex_of[v] == kNone) vertex_of[v] = std::uint32_t(count++);
    }
  std::vector<Triangle> flat_triangles = h.triangles;
  for (auto& t : flat_triangles)
    for (std::uint32_t& v : t) v = vertex_of[v];
  std::vector<std::uint32_t> anchor_vertex;
  for (const std::size_t s : patch.anchor_surfels) {
    const std::uint32_t l = local[s];
    if (l == kNone || vertex_of[l] == kNone) {
      out.failure = "an anchor (surfel " + std::to_string(s) + ") lies outside its patch's triangles";
      return out;
    }
    anchor_vertex.push_back(vertex_of[l]);
  }
  for (const std::uint32_t s : patch.surfels)
    if (vertex_of[local[s]] == kNone) {
      out.failure = "surfel " + std::to_string(s) + " of the patch is on no triangle of its graph";
      return out;
    }
  // Pins: the two anchors farthest apart on the surface.
  std::size_t pa = 0, pb = 1;
  for (std::size_t a = 0; a < patch.anchor_surfels.size(); ++a)
    for (std::size_t b = a + 1; b < patch.anchor_surfels.size(); ++b)
      if (glm::length(positions[patch.anchor_surfels[a]] - positions[patch.anchor_surfels[b]]) >
          glm::length(positions[patch.anchor_surfels[pa]] - positions[patch.anchor_surfels[pb]])) {
        pa = a;
        pb = b;
      }
  const double distance = glm::length(positions[patch.anchor_surfels[pa]] - positions[patch.anchor_surfels[pb]]);
  Neighbourhood flat; // the flattening's view: its triangles by flattening vertex
  flat.triangles = std::move(flat_triangles);
  flat.sides = h.sides;
  const std::vector<Vec2> w = conformal_flattening(flat, count, anchor_vertex[pa], anchor_vertex[pb], distance);
  if (w.empty()) {
    out.failure = "the conformal flattening has no solution (the patch's graph is not connected?)";
    return out;
  }
  out.margin = 0;
  for (std::uint32_t l = 0; l < keep.size(); ++l) out.margin += keep[l];
  out.margin -= patch.surfels.size();

  const AnchorTriangulation& tri = *patch.triangulation;
  const auto& uvs = tri.uvs();
  out.uv.resize(patch.surfels.size());
  std::string failure;
  for (std::size_t k = 0; k < patch.surfels.size(); ++k) {
    const std::uint32_t s = patch.surfels[k];
    const Vec2 p = w[vertex_of[local[s]]];
    std::optional<Vec3> lambda;
    std::size_t chosen = 0;
    for (std::size_t t = 0; t < tri.triangles().size() && !lambda; ++t) {
      const auto& c = tri.triangles()[t];
      const auto l = barycentric(p, w[anchor_vertex[c[0]]], w[anchor_vertex[c[1]]], w[anchor_vertex[c[2]]]);
      if (l && l->x >= -1e-12 && l->y >= -1e-12 && l->z >= -1e-12) {
        lambda = l;
        chosen = t;
      }
    }
    if (!lambda) { // near the border: the triangle the sphere puts it in, extended
      const auto hit = tri.locate(param.directions[s]);
      if (hit) {
        chosen = hit->triangle;
        const auto& c = tri.triangles()[chosen];
        lambda = barycentric(p, w[anchor_vertex[c[0]]], w[anchor_vertex[c[1]]], w[anchor_vertex[c[2]]]);
      }
    }
    if (!lambda) {
      out.failure = "the anchors of a triangle are collinear in the flattening";
      return out;
    }
    const auto& c = tri.triangles()[chosen];
    out.uv[k] = lambda->x * uvs[c[0]] + lambda->y * uvs[c[1]] + lambda->z * uvs[c[2]];
  }
  return out;
}

/// The expected orientation of (u, v) triangles: that of the anchors' triangles (counter-
/// clockwise on the sphere), 0 if they disagree overall.
int anchor_orientation(const AnchorTriangulation& tri) {
  double sum = 0.0;
  for (const auto& t : tri.triangles())
    sum += cross2(tri.uvs()[t[1]] - tri.uvs()[t[0]], tri.uvs()[t[2]] - tri.uvs()[t[0]]);
  return sum > 0.0 ? 1 : (sum < 0.0 ? -1 : 0);
}

PatchContinuity continuity(const Neighbourhood& h, const std::vector<std::uint8_t>& in_patch_global,
                           const SurfelMapping& mapping, int texture, const std::vector<Vec2>& sphere_uv) {
  PatchContinuity c;
  std::vector<std::uint8_t> border(h.global.size(), 0);
  const surfelgraph::SurfelGraph& g = h.graph;
  for (std::uint32_t a = 0; a < g.size(); ++a) {
    const std::uint32_t ga = h.global[a];
    if (!in_patch_global[ga]) continue;
    for (std::uint32_t k = g.offsets[a]; k < g.offsets[a + 1]; ++k) {
      const std::uint32_t b = g.members[k], gb = h.global[b];
      if (h.rim[a] || h.rim[b]) continue;
      Vec2 d = mapping.uv[gb] - mapping.uv[ga];
      d -= glm::round(d); // repeat wrapping
      const double jump = glm::length(d);
      if (in_patch_global[gb]) {
        if (b < a) continue; // each inside edge once
        ++c.inside_edges;
        c.inside_mean += jump;
        c.inside_max = std::max(c.inside_max, jump);
      } else {
        border[a] = 1;
        if (mapping.texture[gb] != texture) continue;
        ++c.border_edges;
        c.border_mean += jump;
        c.border_max = std::max(c.border_max, jump);
      }
    }
  }
  if (c.inside_edges > 0) c.inside_mean /= double(c.inside_edges);
  if (c.border_edges > 0) c.border_mean /= double(c.border_edges);
  std::size_t shifted = 0;
  for (std::uint32_t a = 0; a < border.size(); ++a) {
    if (!border[a]) continue;
    const double shift = glm::length(mapping.uv[h.global[a]] - sphere_uv[h.global[a]]);
    ++shifted;
    c.shift_mean += shift;
    c.shift_max = std::max(c.shift_max, shift);
  }
  if (shifted > 0) c.shift_mean /= double(shifted);
  return c;
}

} // namespace

std::span<const EnumName<PatchMap>> patch_map_names() {
  static constexpr EnumName<PatchMap> kNames[] = {
      {PatchMap::Sphere, "sphere", "barycentric in the sphere's directions: inherits the sphere map's distortion"},
      {PatchMap::Surface, "surface", "barycentric in a conformal flattening of the patch's surface (default)"},
  };
  return kNames;
}
std::string_view to_string(PatchMap m) { return enum_name(patch_map_names(), m); }
PatchMap patch_map_from_string(std::string_view s) { return enum_from_name(patch_map_names(), s, "patch map"); }
std::string_view description(PatchMap m) { return enum_description(patch_map_names(), m); }

std::vector<PatchReport> apply_patch_maps(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                          const spheremap::Parameterization& param,
                                          const std::vector<ResolvedAnchor>& anchors, const PatchMapOptions& options,
                                          SurfelMapping& mapping, Interrupter* interrupter) {
  const std::size_t n = param.size();
  if (positions.size() != n || normals.size() != n || mapping.uv.size() != n)
    throw usage_error("apply_patch_maps: positions, normals, mapping and parameterization differ in size");
  if (options.margin_rings < 1) throw usage_error("apply_patch_maps: the margin needs at least one ring");
  std::vector<PatchReport> reports;
  const StageScope stage(interrupter, "patch maps");
  const std::vector<Vec2> sphere_uv = mapping.uv;
  for (int id = 0; id < kMaxTextures; ++id) {
    const std::optional<AnchorTriangulation> tri = texture_triangulation(param, anchors, &positions, id);
    if (!tri) continue;
    check_interrupt(interrupter, 100.0 * id / kMaxTextures);
    Patch patch;
    patch.texture = id;
    patch.triangulation = &*tri;
    for (const ResolvedAnchor& a : anchors)
      if (a.texture == id) patch.anchor_surfels.push_back(a.surfel);
    std::vector<std::uint8_t> in_patch(n, 0);
    for (std::size_t s = 0; s < n; ++s)
      if (mapping.anchored[s] && mapping.texture[s] == id) {
        patch.surfels.push_back(std::uint32_t(s));
        in_patch[s] = 1;
      }
    PatchReport r;
    r.texture = id;
    r.requested = options.mode_of(id);
    r.surfels = patch.surfels.size();
    Neighbourhood h;
    const SurfacePatch surface = patch.surfels.size() < 3
                                     ? SurfacePatch{"the patch has too few surfels to flatten", {}, 0}
                                     : flatten_patch(positions, normals, param, patch, options.margin_rings, h);
    const int orientation = anchor_orientation(*tri);
    const double aspect = options.aspects[std::size_t(id)];
    // The measures run over the patch graph's triangles, by global surfel index.
    std::vector<Triangle> triangles = h.triangles;
    for (auto& t : triangles)
      for (std::uint32_t& v : t) v = h.global[v];
    r.sphere = measure_texture_distortion(triangles, positions, sphere_uv, in_patch, aspect, orientation);
    if (surface.failure.empty()) {
      r.surface_built = true;
      r.margin = surface.margin;
      std::vector<Vec2> uv = sphere_uv;
      for (std::size_t k = 0; k < patch.surfels.size(); ++k) uv[patch.surfels[k]] = surface.uv[k];
      r.surface = measure_texture_distortion(triangles, positions, uv, in_patch, aspect, orientation);
      if (r.surface.inverted > r.sphere.inverted)
        r.fallback = std::to_string(r.surface.inverted) + " triangles inverted in texture space (the sphere mode's: " +
                     std::to_string(r.sphere.inverted) + ")";
      if (r.requested == PatchMap::Surface && r.fallback.empty()) {
        r.used = PatchMap::Surface;
        for (std::size_t k = 0; k < patch.surfels.size(); ++k) mapping.uv[patch.surfels[k]] = surface.uv[k];
      }
    } else {
      r.fallback = surface.failure;
    }
    if (!h.global.empty()) r.continuity = continuity(h, in_patch, mapping, id, sphere_uv);
    reports.push_back(std::move(r));
  }
  return reports;
}

} // namespace levelset::texturemap
