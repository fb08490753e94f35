#include "levelset/surfelgraph/fans.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "levelset/surfels/neighbor_query.h"
#include "surface_predicates.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace levelset::surfelgraph {
namespace {

using detail::facing_apart;
using detail::other_sheet;
constexpr double kPi = std::numbers::pi;

struct P2 {
  double x = 0.0, y = 0.0;
};

/// A convex polygon, counter-clockwise; label[e] names the constraint that made the edge from
/// vertex e to vertex e+1 (-1: the initial box).
struct Cell {
  std::vector<P2> v;
  std::vector<int> label;
};

/// Clips the cell by { p : p . q <= |q|^2 / 2 } (the half plane of the origin against q).
void clip(Cell& cell, const P2& q, int label, Cell& out) {
  const double c = 0.5 * (q.x * q.x + q.y * q.y);
  auto side = [&](const P2& p) { return p.x * q.x + p.y * q.y - c; }; // <= 0 inside
  out.v.clear();
  out.label.clear();
  const std::size_t n = cell.v.size();
  for (std::size_t e = 0; e < n; ++e) {
    const P2& a = cell.v[e];
    const P2& b = cell.v[(e + 1) % n];
    const double sa = side(a), sb = side(b);
    const bool in_a = sa <= 0.0, in_b = sb <= 0.0;
    auto cut = [&]() {
      const double t = sa / (sa - sb);
      return P2{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    };
    if (in_a) {
      out.v.push_back(a);
      out.label.push_back(cell.label[e]);
      if (!in_b) {
        out.v.push_back(cut());
        out.label.push_back(label);
      }
    } else if (in_b) {
      out.v.push_back(cut());
      out.label.push_back(cell.label[e]);
    }
  }
  std::swap(cell, out);
}

/// Ring of one surfel: natural neighbours in the tangent plane, counter-clockwise.
void surfel_ring(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals, std::size_t i,
                 const std::vector<surfels::Neighbor>& nn, std::vector<std::uint32_t>& ring, std::vector<std::uint8_t>& closed,
                 std::vector<double>& weights, double& cell_radius) {
  ring.clear();
  closed.clear();
  weights.clear();
  cell_radius = std::numeric_limits<double>::infinity();
  const Vec3 ni = normals[i];
  // Neighbours on the far side of a thin part (opposite normals) or on a sheet in front or behind
  // are not surface neighbours.
  std::vector<std::size_t> cand;
  Vec3 mean_normal = ni;
  for (const surfels::Neighbor& nb : nn) {
    if (nb.index == i || !(nb.distance_squared > 0.0)) continue;
    if (facing_apart(ni, normals[nb.index])) continue;
    if (other_sheet(positions[i], ni, positions[nb.index], normals[nb.index])) continue;
    cand.push_back(nb.index);
    mean_normal += normals[nb.index];
  }
  if (cand.size() < 3) return;
  const double ml = glm::length(mean_normal);
  const Vec3 ns = ml > 1e-12 ? mean_normal / ml : glm::normalize(ni);
  const Vec3 e1 = orthogonal(ns), e2 = glm::cross(ns, e1);
  std::vector<P2> q(cand.size());
  double extent = 0.0;
  for (std::size_t k = 0; k < cand.size(); ++k) {
    const Vec3 d = positions[cand[k]] - positions[i];
    q[k] = {glm::dot(d, e1), glm::dot(d, e2)};
    extent = std::max(extent, std::hypot(q[k].x, q[k].y));
  }
  if (!(extent > 0.0)) return;
  const double box = 4.0 * extent;
  Cell cell{{{-box, -box}, {box, -box}, {box, box}, {-box, box}}, {-1, -1, -1, -1}};
  Cell scratch;
  for (std::size_t k = 0; k < cand.size(); ++k) {
    if (std::hypot(q[k].x, q[k].y) < 1e-9 * extent) continue; // coincident in the plane
    clip(cell, q[k], int(k), scratch);
    if (cell.v.size() < 3) return;
  }
  cell_radius = 0.0;
  for (const P2& v : cell.v) cell_radius = std::max(cell_radius, std::hypot(v.x, v.y));
  const std::size_t n = cell.label.size();
  std::vector<int> labels;
  for (std::size_t e = 0; e < n; ++e) {
    if (cell.label[e] < 0) continue;
    const int next = cell.label[(e + 1) % n];
    bool is_closed = next >= 0;
    if (is_closed) {
      // The fan triangle must also be positively oriented in 3D against the surfel normals
      // (as a mesh triangle is): where the tangent-plane projection folds the surface (sharp
      // edges, high curvature against the sampling) the side counts as open.
      const std::size_t a = cand[std::size_t(cell.label[e])], b = cand[std::size_t(next)];
      const Vec3 t = glm::cross(positions[a] - positions[i], positions[b] - positions[i]);
      is_closed = glm::dot(t, ni + normals[a] + normals[b]) > 0.0;
    }
    ring.push_back(std::uint32_t(cand[std::size_t(cell.label[e])]));
    closed.push_back(is_closed ? 1 : 0);
    labels.push_back(cell.label[e]);
  }
  // Relaxation weights: mean value weights (Floater 2003) when every side is closed.
  const std::size_t m = ring.size();
  if (m == 0) return;
  bool all_closed = true;
  for (std::uint8_t c : closed) all_closed = all_closed && c != 0;
  weights.resize(m);
  std::vector<double> alpha(m, 0.0);
  for (std::size_t k = 0; k < m; ++k) {
    const P2& a = q[std::size_t(labels[k])];
    const P2& b = q[std::size_t(labels[(k + 1) % m])];
    alpha[k] = std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
    if (!(alpha[k] > 1e-6 && alpha[k] < kPi - 1e-3)) all_closed = false;
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const P2& a = q[std::size_t(labels[k])];
    const double len = std::max(std::hypot(a.x, a.y), 1e-300);
    weights[k] = all_closed ? (std::tan(0.5 * alpha[(k + m - 1) % m]) + std::tan(0.5 * alpha[k])) / len : 1.0 / len;
    sum += weights[k];
  }
  for (double& w : weights) w /= sum;
}

/// The closed fan triangles that at least two of their three surfels' fans contain.
std::vector<std::array<std::uint32_t, 3>> consensus_triangles(const std::vector<std::vector<std::uint32_t>>& rings,
                                                              const std::vector<std::vector<std::uint8_t>>& closed) {
  using Tri = std::array<std::uint32_t, 3>;
  std::vector<Tri> all;
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const std::size_t m = rings[i].size();
    for (std::size_t k = 0; k < m; ++k) {
      if (closed[i][k] == 0) continue;
      Tri t{std::uint32_t(i), rings[i][k], rings[i][(k + 1) % m]};
      // Rotate the smallest index first (orientation kept), so every fan names it alike.
      while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
      all.push_back(t);
    }
  }
  std::sort(all.begin(), all.end());
  std::vector<Tri> out;
  for (std::size_t b = 0; b < all.size();) {
    std::size_t e = b + 1;
    while (e < all.size() && all[e] == all[b]) ++e;
    if (e - b >= 2) out.push_back(all[b]);
    b = e;
  }
  return out;
}

} // namespace

SurfaceFans build_surface_fans(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                               const FanOptions& options, Interrupter* interrupter) {
  if (normals.size() != positions.size())
    throw bad_input("surface fans: " + std::to_string(positions.size()) + " positions but " +
                    std::to_string(normals.size()) + " normals");
  const std::size_t n = positions.size();
  const std::size_t k = std::size_t(std::max(options.neighbours, 4));
  SurfaceFans fans;
  fans.offsets.assign(n + 1, 0);
  if (n == 0) return fans;
  std::vector<std::vector<std::uint32_t>> rings(n);
  std::vector<std::vector<std::uint8_t>> closed(n);
  std::vector<std::vector<double>> weights(n);
  const surfels::NeighborQuery tree{std::span<const Vec3>(positions)};
  parallel_for_blocks(n, interrupter, [&](std::size_t i) {
    std::vector<surfels::Neighbor> nn;
    double cell_radius = 0.0;
    // A point farther than twice the cell's radius cannot clip the cell; until the k nearest
    // reach that far the ring may miss natural neighbours (anisotropic sampling: a pole
    // surfel far from a dense ring around it), so k doubles, up to max_neighbours.
    for (std::size_t kk = k;; kk *= 2) {
      tree.knn(positions[i], kk + 1, nn);
      surfel_ring(positions, normals, i, nn, rings[i], closed[i], weights[i], cell_radius);
      if (kk * 2 > std::size_t(std::max(options.max_neighbours, 0)) || nn.size() < kk + 1 ||
          2.0 * cell_radius < std::sqrt(nn.back().distance_squared))
        break;
    }
  });
  for (std::size_t i = 0; i < n; ++i) fans.offsets[i + 1] = fans.offsets[i] + std::uint32_t(rings[i].size());
  fans.members.reserve(fans.offsets[n]);
  fans.closed.reserve(fans.offsets[n]);
  fans.weights.reserve(fans.offsets[n]);
  fans.consensus = consensus_triangles(rings, closed);
  for (std::size_t i = 0; i < n; ++i) {
    fans.members.insert(fans.members.end(), rings[i].begin(), rings[i].end());
    fans.closed.insert(fans.closed.end(), closed[i].begin(), closed[i].end());
    fans.weights.insert(fans.weights.end(), weights[i].begin(), weights[i].end());
  }
  return fans;
}

} // namespace levelset::surfelgraph
