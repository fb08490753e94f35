// Coarse-to-fine embedding of the surfel graph on the sphere. See hierarchical_embedding.h.
#include "levelset/spheremap/hierarchical_embedding.h"
#include "levelset/base/error.h"

#include "progressive_mesh.h"
#include "sphere_detail.h"
#include "levelset/surfelgraph/surfel_graph.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace levelset::spheremap {
namespace {

using Clock = std::chrono::steady_clock;
using Index = std::uint32_t;
using detail::Ring;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Area of the triangle of side lengths a, b, c (Kahan's form of Heron's, stable for needles),
/// at least 1e-3 of the longest side squared: a flat triangle has no conformal image, and a
/// zero area would let its image collapse for free.
double surface_area(double a, double b, double c) {
  if (a < b) std::swap(a, b);
  if (a < c) std::swap(a, c);
  if (b < c) std::swap(b, c);
  const double heron = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
  return std::max(heron > 0.0 ? 0.25 * std::sqrt(heron) : 0.0, 1e-3 * a * a);
}

/// A surface triangle: its sides (a b, b c, c a) and area.
struct SurfaceTriangle {
  double ab, bc, ca, area;
};

/// Side lengths of the surface triangles: the graph's intrinsic ones (an edge made by an
/// intrinsic flip is a path over the surface, not a chord), but chords for a
/// triangle of the coarser levels, whose sides mixed from both can break the triangle
/// inequality (and with it make the distortion negative).
class SideLengths {
public:
  SideLengths(const surfelgraph::SurfelGraph& g, const std::vector<Vec3>& positions) : positions_(positions) {
    intrinsic_.reserve(g.members.size());
    for (std::size_t i = 0; i < g.size(); ++i)
      for (std::uint32_t k = g.offsets[i]; k < g.offsets[i + 1]; ++k)
        intrinsic_.emplace(key(Index(i), g.members[k]), g.lengths[k]);
  }
  [[nodiscard]] SurfaceTriangle triangle(Index a, Index b, Index c) const {
    const auto ab = intrinsic_.find(key(a, b)), bc = intrinsic_.find(key(b, c)), ca = intrinsic_.find(key(c, a));
    if (ab != intrinsic_.end() && bc != intrinsic_.end() && ca != intrinsic_.end()) {
      const double x = ab->second, y = bc->second, z = ca->second;
      if (x < y + z && y < z + x && z < x + y) return {x, y, z, surface_area(x, y, z)};
    }
    const double x = glm::length(positions_[a] - positions_[b]), y = glm::length(positions_[b] - positions_[c]),
                 z = glm::length(positions_[c] - positions_[a]);
    return {x, y, z, surface_area(x, y, z)};
  }

private:
  static std::uint64_t key(Index a, Index b) {
    return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
  }
  const std::vector<Vec3>& positions_;
  std::unordered_map<std::uint64_t, double> intrinsic_;
};

/// The distortion of the map from a surface triangle to the spherical triangle (d0, d1, d2):
/// area3 (s1/s2 + s2/s1) (s1 s2 + 1/(s1 s2))^theta, infinite unless the spherical triangle is
/// counter-clockwise seen from outside. The spherical triangle is measured by its chord
/// triangle projected along its mean direction m: the chord triangle itself for a small
/// triangle, and zero as the triangle opens to a hemisphere (three corners on a great circle,
/// where it turns over while its chord triangle is still big).
class Distortion {
public:
  Distortion(double theta, double area_scale) : theta_(theta), area_scale_(area_scale) {}

  /// `surface` has the sides (d0 d1, d1 d2, d2 d0).
  [[nodiscard]] double operator()(const Vec3& d0, const Vec3& d1, const Vec3& d2,
                                  const SurfaceTriangle& surface) const {
    const double l01 = surface.ab, l12 = surface.bc, l20 = surface.ca, area3 = surface.area;
    const Vec3 sum = d0 + d1 + d2;
    const double sum_length = glm::length(sum);
    if (!(sum_length > 0.0)) return kInfinity;
    const Vec3 m = sum / sum_length;
    const Vec3 q0 = d0 - glm::dot(d0, m) * m, q1 = d1 - glm::dot(d1, m) * m, q2 = d2 - glm::dot(d2, m) * m;
    const Vec3 e1 = q1 - q0, e2 = q2 - q0;
    const double twice_area = glm::dot(glm::cross(e1, e2), m);
    // Positive by more than rounding: against the longest side, so whichever corner the edge
    // vectors start from (a triangle valid for one of its surfels and not for another stops
    // that one's relaxation).
    const double longest2 = std::max({glm::dot(e1, e1), glm::dot(e2, e2), glm::dot(e2 - e1, e2 - e1)});
    if (!(twice_area > 1e-10 * longest2)) return kInfinity;
    // |J|^2 of the map sphere -> surface times (2 A_sphere)^2: the sum over the corners of
    // (the two edges' dot product) * (the opposite surface side)^2.
    const double frobenius = (glm::dot(e1, e2) * l12 * l12 + glm::dot(q0 - q1, q2 - q1) * l20 * l20 +
                              glm::dot(q0 - q2, q1 - q2) * l01 * l01) /
                             (twice_area * twice_area);
    const double ratio = 2.0 * area3 / twice_area;                // s1 s2 of that map
    const double angle = frobenius / ratio;                        // s1/s2 + s2/s1
    const double scaled = ratio * area_scale_;                     // with the areas scaled to the sphere's
    return area3 * angle * std::pow(scaled + 1.0 / scaled, theta_);
  }

private:
  double theta_, area_scale_;
};

/// Moves single surfels within the kernels of their rings to lower the distortion.
class Relaxer {
public:
  Relaxer(const std::vector<Ring>& rings, const SideLengths& lengths, const Distortion& distortion,
          std::vector<Vec3>& d)
      : rings_(rings), lengths_(lengths), distortion_(distortion), d_(d), triangles_(rings.size()),
        stale_(rings.size(), 1) {}

  /// The distortion of v's triangles with v at x.
  [[nodiscard]] double energy(Index v, const Vec3& x) const {
    const Ring& r = rings_[v];
    const std::vector<SurfaceTriangle>& surface = triangles(v);
    double sum = 0.0;
    for (std::size_t k = 0; k < r.size() && sum < kInfinity; ++k)
      sum += distortion_(x, d_[r[k]], d_[r[(k + 1) % r.size()]], surface[k]);
    return sum;
  }

  /// The rings of these surfels changed (a collapse undone).
  void changed(const detail::Collapse& c) {
    stale_[c.removed] = stale_[c.kept] = 1;
    for (Index a : c.ring) stale_[a] = 1;
  }

  /// A first place for a surfel put back (its ring starts with the surfel it was collapsed
  /// into): the centroid of its ring's kernel, clipped in the gnomonic plane of the ring's mean
  /// or, if the kernel misses that one's hemisphere, of a point in the kept surfel's wedge
  /// between its two ring neighbours, nearer and nearer to it.
  [[nodiscard]] bool place(Index v) {
    const Ring& r = rings_[v];
    Vec3 mean(0.0);
    for (Index a : r) mean += d_[a];
    if (glm::length(mean) > 0.0 && place_in_kernel(v, glm::normalize(mean))) return true;
    const Vec3& u = d_[r[0]];
    auto tangent_to = [&](const Vec3& a) { return glm::normalize(a - glm::dot(a, u) * u); };
    const Vec3 to_first = tangent_to(d_[r[1]]), to_last = tangent_to(d_[r.back()]);
    double wedge = std::atan2(glm::dot(glm::cross(to_first, to_last), u), glm::dot(to_first, to_last));
    if (wedge <= 0.0) wedge += 2.0 * std::numbers::pi;
    const Vec3 bisector = std::cos(wedge / 2.0) * to_first + std::sin(wedge / 2.0) * glm::cross(u, to_first);
    double step = kInfinity; // half the distance to the nearest other ring member
    for (std::size_t k = 1; k < r.size(); ++k) step = std::min(step, 0.5 * glm::length(d_[r[k]] - u));
    for (int attempt = 0; attempt < 60; ++attempt, step *= 0.5) {
      const Vec3 x = glm::normalize(u + step * bisector);
      if (energy(v, x) < kInfinity) {
        if (!place_in_kernel(v, x)) d_[v] = x;
        return true;
      }
    }
    return false;
  }

  /// Steps of gradient descent (central differences in the tangent plane) with backtracking:
  /// a step is taken only if it lowers the energy, which is infinite outside the kernel.
  /// Returns the steps taken.
  std::size_t relax(Index v, int iterations) {
    std::size_t moves = 0;
    double e = energy(v, d_[v]);
    if (!(e < kInfinity)) return 0;
    for (int it = 0; it < iterations; ++it) {
      const Vec3 x = d_[v];
      const Vec3 t1 = orthogonal(x), t2 = glm::cross(x, t1);
      const double scale = nearest_member(v, x);
      // Near the kernel's edge the differences need a step that stays inside it.
      double gx = kInfinity, gy = kInfinity;
      for (double h = 1e-4 * scale; h > 1e-13 * scale && !(std::isfinite(gx) && std::isfinite(gy)); h *= 0.1) {
        gx = (energy(v, glm::normalize(x + h * t1)) - energy(v, glm::normalize(x - h * t1))) / (2.0 * h);
        gy = (energy(v, glm::normalize(x + h * t2)) - energy(v, glm::normalize(x - h * t2))) / (2.0 * h);
      }
      const double g = std::hypot(gx, gy);
      if (!(g > 0.0) || !std::isfinite(g)) break;
      const Vec3 down = -(gx * t1 + gy * t2) / g;
      bool moved = false;
      for (double step = 0.5 * scale; step > 1e-12 * scale && !moved; step *= 0.5) {
        const Vec3 y = glm::normalize(x + step * down);
        const double ey = energy(v, y);
        if (ey < e) d_[v] = y, e = ey, moved = true;
      }
      if (!moved) break;
      ++moves;
    }
    return moves;
  }

private:
  /// Puts v at the centroid of its ring's kernel as seen in the gnomonic plane of `seed`
  /// (where great circles are lines; clipped to 80 degrees about it), if that is nonempty
  /// and the place valid.
  bool place_in_kernel(Index v, const Vec3& seed) {
    struct Point {
      double x, y;
    };
    const double reach = std::tan(80.0 * std::numbers::pi / 180.0);
    std::vector<Point> polygon{{-reach, -reach}, {reach, -reach}, {reach, reach}, {-reach, reach}}, clipped;
    const Vec3 t1 = orthogonal(seed), t2 = glm::cross(seed, t1);
    const Ring& r = rings_[v];
    for (std::size_t k = 0; k < r.size() && !polygon.empty(); ++k) {
      // Left of the great circle a -> b: x . (a x b) > 0, with x = seed + X t1 + Y t2.
      const Vec3 normal = glm::cross(d_[r[k]], d_[r[(k + 1) % r.size()]]);
      const double c0 = glm::dot(normal, seed), cx = glm::dot(normal, t1), cy = glm::dot(normal, t2);
      auto side = [&](const Point& p) { return c0 + cx * p.x + cy * p.y; };
      clipped.clear();
      for (std::size_t i = 0; i < polygon.size(); ++i) { // Sutherland-Hodgman against one half-plane
        const Point& p = polygon[i];
        const Point& q = polygon[(i + 1) % polygon.size()];
        const double sp = side(p), sq = side(q);
        if (sp > 0.0) clipped.push_back(p);
        if ((sp > 0.0) != (sq > 0.0)) {
          const double t = sp / (sp - sq);
          clipped.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
        }
      }
      std::swap(polygon, clipped);
    }
    if (polygon.size() < 3) return false;
    double area = 0.0, cx = 0.0, cy = 0.0;
    for (std::size_t i = 0; i < polygon.size(); ++i) {
      const Point& p = polygon[i];
      const Point& q = polygon[(i + 1) % polygon.size()];
      const double w = p.x * q.y - q.x * p.y;
      area += w, cx += (p.x + q.x) * w, cy += (p.y + q.y) * w;
    }
    if (!(area > 0.0)) return false;
    const Vec3 x = glm::normalize(seed + (cx / (3.0 * area)) * t1 + (cy / (3.0 * area)) * t2);
    if (!(energy(v, x) < kInfinity)) return false;
    d_[v] = x;
    return true;
  }

  /// The distance from x to the nearest member of v's ring.
  [[nodiscard]] double nearest_member(Index v, const Vec3& x) const {
    double nearest = kInfinity;
    for (Index a : rings_[v]) nearest = std::min(nearest, glm::length(d_[a] - x));
    return nearest;
  }

  /// The surface triangles of v's ring, computed again after its ring changed (a hash lookup
  /// per side is most of an energy's cost otherwise).
  [[nodiscard]] const std::vector<SurfaceTriangle>& triangles(Index v) const {
    if (stale_[v]) {
      const Ring& r = rings_[v];
      triangles_[v].clear();
      for (std::size_t k = 0; k < r.size(); ++k)
        triangles_[v].push_back(lengths_.triangle(v, r[k], r[(k + 1) % r.size()]));
      stale_[v] = 0;
    }
    return triangles_[v];
  }

  const std::vector<Ring>& rings_;
  const SideLengths& lengths_;
  const Distortion& distortion_;
  std::vector<Vec3>& d_;
  mutable std::vector<std::vector<SurfaceTriangle>> triangles_;
  mutable std::vector<std::uint8_t> stale_;
};

/// Weight of the area distortion (see the header).
constexpr double kTheta = 0.1;

} // namespace

std::vector<Vec3> hierarchical_directions(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                          const Vec3& center, Interrupter* interrupter, HierarchicalStats* stats) {
  const surfelgraph::SurfaceFans fans = surfelgraph::build_surface_fans(positions, normals, {}, interrupter);
  return hierarchical_directions(fans, positions, normals, center, interrupter, stats);
}

std::vector<Vec3> hierarchical_directions(const surfelgraph::SurfaceFans& fans, const std::vector<Vec3>& positions,
                                          const std::vector<Vec3>& normals, const Vec3& center,
                                          Interrupter* interrupter, HierarchicalStats* stats_out,
                                          const surfelgraph::PlanarSurfelGraph* prebuilt) {
  const std::size_t n = positions.size();
  if (normals.size() != n || fans.size() != n)
    throw usage_error("hierarchical embedding: " + std::to_string(n) + " positions but " +
                                std::to_string(normals.size()) + " normals and " + std::to_string(fans.size()) +
                                " fans");
  if (n < 4) throw usage_error("hierarchical embedding: fewer than 4 surfels");
  HierarchicalStats stats;
  if (interrupter != nullptr) interrupter->start("hierarchical embedding");
  const auto t0 = Clock::now();
  surfelgraph::PlanarSurfelGraph built;
  if (prebuilt == nullptr)
    built.graph = surfelgraph::planar_surfel_graph(fans, positions, normals, interrupter, built.stats);
  else if (prebuilt->graph.size() != n)
    throw usage_error("hierarchical embedding: a graph of " + std::to_string(prebuilt->graph.size()) +
                      " surfels for " + std::to_string(n));
  const surfelgraph::SurfelGraph& graph = prebuilt != nullptr ? prebuilt->graph : built.graph;
  const surfelgraph::SurfelGraphStats& graph_stats = prebuilt != nullptr ? prebuilt->stats : built.stats;
  stats.graph_edges = graph_stats.edges;
  std::vector<Ring> rings;
  try {
    rings = detail::triangulated_sphere(graph);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Cancelled) throw;
    throw internal_error("hierarchical embedding: " + e.message());
  }
  stats.seconds_graph = seconds_since(t0);

  const auto t1 = Clock::now();
  detail::SimplificationStats simplification;
  std::vector<detail::Collapse> history;
  try {
    history = detail::simplify_to_tetrahedron(rings, positions, interrupter, simplification);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Cancelled) throw;
    throw internal_error("hierarchical embedding: " + e.message());
  }
  stats.collapses = simplification.collapses;
  stats.relaxed_collapses = simplification.relaxed;
  stats.seconds_simplify = seconds_since(t1);
  check_interrupt(interrupter, 10.0);

  const auto t2 = Clock::now();
  const SideLengths lengths(graph, positions);
  double total_area = 0.0; // of the graph's triangles, each seen from its three corners
  for (std::size_t v = 0; v < n; ++v) {
    const std::uint32_t m = graph.degree(v);
    for (std::uint32_t k = 0; k < m; ++k) {
      const Index a = graph.members[graph.offsets[v] + k], b = graph.members[graph.offsets[v] + (k + 1) % m];
      total_area += lengths.triangle(Index(v), a, b).area / 3.0;
    }
  }
  const Distortion distortion(kTheta, 4.0 * std::numbers::pi / total_area);

  // The tetrahedron left, on a regular one, mirrored if its triangles came out clockwise.
  std::vector<Vec3> d(n, Vec3(0.0));
  std::vector<Index> corners;
  for (std::size_t i = 0; i < n; ++i)
    if (!rings[i].empty()) corners.push_back(Index(i));
  const double s = 1.0 / std::sqrt(3.0);
  const Vec3 regular[4] = {Vec3(s, s, s), Vec3(s, -s, -s), Vec3(-s, s, -s), Vec3(-s, -s, s)};
  for (std::size_t k = 0; k < 4; ++k) d[corners[k]] = regular[k];
  const Ring& first = rings[corners[0]];
  if (detail::spherical_orientation(d[corners[0]], d[first[0]], d[first[1]]) < 0.0)
    std::swap(d[corners[2]], d[corners[3]]);

  Relaxer relaxer(rings, lengths, distortion, d);
  auto sweep = [&](int iterations) {
    for (std::size_t i = 0; i < n; ++i)
      if (!rings[i].empty()) stats.moves += relaxer.relax(Index(i), iterations);
    ++stats.sweeps;
  };
  sweep(10);
  std::size_t count = 4, last_sweep = 4;
  for (std::size_t h = history.size(); h-- > 0;) {
    const detail::Collapse& c = history[h];
    detail::undo_collapse(rings, c);
    relaxer.changed(c);
    ++count;
    if (!relaxer.place(c.removed))
      throw internal_error("hierarchical embedding: no place inside the ring of surfel " +
                               std::to_string(c.removed));
    stats.moves += relaxer.relax(c.removed, 5);
    stats.moves += relaxer.relax(c.kept, 2);
    if (count >= last_sweep + last_sweep / 4) {
      sweep(2);
      sweep(2);
      last_sweep = count;
      check_interrupt(interrupter, 10.0 + 70.0 * double(count) / double(n));
    }
  }
  constexpr int kFinalSweeps = 20;
  for (int i = 0; i < kFinalSweeps; ++i) {
    sweep(3);
    check_interrupt(interrupter, 80.0 + 20.0 * double(i + 1) / kFinalSweeps);
  }

  for (std::size_t v = 0; v < n; ++v) stats.energy += relaxer.energy(Index(v), d[v]) / 3.0;
  stats.energy /= total_area;
  detail::align_with_model(d, positions, center);
  stats.seconds_refine = seconds_since(t2);
  if (interrupter != nullptr) interrupter->end();
  if (stats_out != nullptr) *stats_out = stats;
  return d;
}

} // namespace levelset::spheremap
