// Fold-over repair on the sphere: surface fans (local Delaunay rings), fold test, Tutte-like
// relaxation of the folded regions with a fixed ring around them. See repair.h.
#include "levelset/mapping/repair.h"

#include "levelset/surfels/neighbor_query.h"
#include "levelset/base/parallel.h"
#include "sphere_detail.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace levelset::mapping {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;

using detail::orthogonal;
using detail::valid_direction;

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
                 const std::vector<Neighbor>& nn, std::vector<std::uint32_t>& ring, std::vector<std::uint8_t>& closed,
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
  for (const Neighbor& nb : nn) {
    if (nb.index == i || !(nb.distance_squared > 0.0)) continue;
    if (detail::facing_apart(ni, normals[nb.index])) continue;
    if (detail::other_sheet(positions[i], ni, positions[nb.index], normals[nb.index])) continue;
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

/// The fan graph made symmetric, CSR: the mutual edges (j in ring(i) and i in ring(j)), which
/// are closer to one planar triangulation than the union of the rings; a surfel with fewer
/// than 3 mutual neighbours keeps its whole ring (both ways).
void symmetric_graph(const SurfaceFans& fans, std::vector<std::uint32_t>& offsets,
                     std::vector<std::uint32_t>& adjacency) {
  const std::size_t n = fans.size();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
  directed.reserve(fans.members.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = fans.offsets[i]; k < fans.offsets[i + 1]; ++k)
      directed.emplace_back(std::uint32_t(i), fans.members[k]);
  std::sort(directed.begin(), directed.end());
  auto has = [&](std::uint32_t a, std::uint32_t b) {
    return std::binary_search(directed.begin(), directed.end(), std::make_pair(a, b));
  };
  std::vector<std::uint32_t> mutual(n, 0);
  for (const auto& [a, b] : directed)
    if (has(b, a)) ++mutual[a];
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(2 * directed.size());
  for (const auto& [a, b] : directed) {
    if (has(b, a)) {
      edges.emplace_back(a, b);
    } else if (mutual[a] < 3 || mutual[b] < 3) {
      edges.emplace_back(a, b);
      edges.emplace_back(b, a);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  offsets.assign(n + 1, 0);
  adjacency.resize(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    ++offsets[edges[e].first + 1];
    adjacency[e] = edges[e].second;
  }
  for (std::size_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
}

void check_sizes(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals) {
  if (normals.size() != positions.size())
    throw std::invalid_argument("surface fans: " + std::to_string(positions.size()) + " positions but " +
                                std::to_string(normals.size()) + " normals");
}

} // namespace

SurfaceFans build_surface_fans(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals, int neighbours,
                               Interrupter* interrupter, int max_neighbours) {
  check_sizes(positions, normals);
  const std::size_t n = positions.size();
  const std::size_t k = std::size_t(std::max(neighbours, 4));
  SurfaceFans fans;
  fans.offsets.assign(n + 1, 0);
  if (n == 0) return fans;
  std::vector<std::vector<std::uint32_t>> rings(n);
  std::vector<std::vector<std::uint8_t>> closed(n);
  std::vector<std::vector<double>> weights(n);
  const NeighborQuery tree{std::span<const Vec3>(positions)};
  detail::for_each_surfel(n, interrupter, [&](std::size_t i) {
    std::vector<Neighbor> nn;
    double cell_radius = 0.0;
    // A point farther than twice the cell's radius cannot clip the cell; until the k nearest
    // reach that far the ring may miss natural neighbours (anisotropic sampling: a pole
    // surfel far from a dense ring around it), so k doubles, up to max_neighbours.
    for (std::size_t kk = k;; kk *= 2) {
      tree.knn(positions[i], kk + 1, nn);
      surfel_ring(positions, normals, i, nn, rings[i], closed[i], weights[i], cell_radius);
      if (kk * 2 > std::size_t(std::max(max_neighbours, 0)) || nn.size() < kk + 1 ||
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

std::vector<std::uint8_t> find_folds(const SurfaceFans& fans, const std::vector<Vec3>& directions) {
  const std::size_t n = fans.size();
  if (directions.size() != n)
    throw std::invalid_argument("find_folds: " + std::to_string(n) + " fans but " + std::to_string(directions.size()) +
                                " directions");
  std::vector<std::uint8_t> invalid(n, 0);
  for (std::size_t i = 0; i < n; ++i) invalid[i] = valid_direction(directions[i]) ? 0 : 1;
  std::vector<std::uint8_t> folded = invalid;
  for (const auto& t : fans.consensus) {
    const bool positive = detail::spherical_orientation(directions[t[0]], directions[t[1]], directions[t[2]]) > 0.0;
    if (positive && invalid[t[0]] == 0 && invalid[t[1]] == 0 && invalid[t[2]] == 0) continue;
    for (std::uint32_t v : t) folded[v] = 1;
  }
  return folded;
}

SurfaceFans build_surface_fans(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                               const RepairOptions& options, Interrupter* interrupter) {
  return build_surface_fans(positions, normals, options.neighbours, interrupter, options.max_neighbours);
}

RepairStats repair_foldovers(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                             std::vector<Vec3>& directions, const RepairOptions& options, Interrupter* interrupter) {
  check_sizes(positions, normals);
  if (directions.size() != positions.size())
    throw std::invalid_argument("repair: " + std::to_string(positions.size()) + " surfels but " +
                                std::to_string(directions.size()) + " directions");
  const auto t0 = Clock::now();
  const SurfaceFans fans = build_surface_fans(positions, normals, options, interrupter);
  RepairStats s = repair_foldovers(fans, directions, options, interrupter);
  s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return s;
}

RepairStats repair_foldovers(const SurfaceFans& fans, std::vector<Vec3>& directions, const RepairOptions& options,
                             Interrupter* interrupter) {
  const auto t0 = Clock::now();
  const std::size_t n = fans.size();
  if (directions.size() != n)
    throw std::invalid_argument("repair: " + std::to_string(n) + " fans but " + std::to_string(directions.size()) +
                                " directions");
  RepairStats s;
  std::vector<std::uint8_t> folded = find_folds(fans, directions);
  auto count = [](const std::vector<std::uint8_t>& v) {
    std::size_t c = 0;
    for (std::uint8_t x : v) c += x;
    return c;
  };
  s.folded_before = count(folded);
  s.folded_after = s.folded_before;
  std::vector<std::uint32_t> adj_offsets, adjacency;
  symmetric_graph(fans, adj_offsets, adjacency);
  // The best state seen (fewest folded surfels): a round that makes things worse is undone.
  const std::vector<Vec3> input = directions;
  std::vector<Vec3> best = directions;
  std::size_t best_folded = s.folded_before;
  std::vector<std::uint8_t> in_region(n, 0);
  std::vector<std::uint32_t> region, frontier, next;
  auto elapsed = [&]() { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  // The relaxed region never covers more than a third of the surfels: it needs a fixed boundary
  // (on the whole sphere the centroid iteration collapses to a point, and a region with a
  // small boundary shrinks towards it).
  const std::size_t max_region = n / 3;

  // One Gauss–Seidel update of surfel i (over-relaxed by omega, along the chord); returns how
  // far it moved (chord length).
  auto relax = [&](std::uint32_t i, double omega = 1.0) {
    Vec3 sum{0.0};
    if (fans.ring_size(i) >= 3) {
      for (std::uint32_t k = fans.offsets[i]; k < fans.offsets[i + 1]; ++k) {
        const Vec3& dj = directions[fans.members[k]];
        if (valid_direction(dj)) sum += fans.weights[k] * dj;
      }
    } else {
      for (std::uint32_t k = adj_offsets[i]; k < adj_offsets[i + 1]; ++k) {
        const Vec3& dj = directions[adjacency[k]];
        if (valid_direction(dj)) sum += dj;
      }
    }
    const double len = glm::length(sum);
    if (!(len > 1e-300)) return 0.0;
    const Vec3 old = directions[i];
    Vec3 d = sum / len;
    if (omega != 1.0 && valid_direction(old)) d = glm::normalize(old + omega * (d - old));
    if (d == old) return 0.0;
    directions[i] = d;
    return valid_direction(old) ? glm::length(d - old) : 2.0;
  };

  int stalled = 0; // rounds since the best state last improved
  for (int round = 0; round < options.max_rounds && s.folded_after > 0 && stalled < options.patience; ++round) {
    if (elapsed() > options.max_seconds) {
      s.time_limit_hit = true;
      break;
    }
    check_interrupt(interrupter, 100.0 * double(round) / double(std::max(options.max_rounds, 1)));
    ++s.rounds;
    // Region: folded surfels dilated by `rings` rings of the fan graph.
    std::fill(in_region.begin(), in_region.end(), 0);
    region.clear();
    frontier.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (folded[i] != 0) {
        in_region[i] = 1;
        region.push_back(std::uint32_t(i));
        frontier.push_back(std::uint32_t(i));
      }
    const int rings = std::max(options.dilation, 0) + std::max(options.growth, 0) * round;
    for (int r = 0; r < rings && !frontier.empty() && region.size() < max_region; ++r) {
      next.clear();
      for (std::uint32_t i : frontier)
        for (std::uint32_t k = adj_offsets[i]; k < adj_offsets[i + 1]; ++k) {
          const std::uint32_t j = adjacency[k];
          if (in_region[j] == 0 && region.size() < max_region) {
            in_region[j] = 1;
            region.push_back(j);
            next.push_back(j);
          }
        }
      std::swap(frontier, next);
    }
    // Gauss–Seidel sweeps: d_i <- normalize(sum of the ring's directions).
    const int sweeps = std::max(options.sweeps_per_round, 1) * std::min(1 + round, 5);
    for (int sweep = 0; sweep < sweeps; ++sweep) {
      double largest = 0.0;
      for (std::uint32_t i : region) largest = std::max(largest, relax(i));
      ++s.sweeps;
      if (largest < options.tolerance) break;
      if ((sweep & 63) == 63 && elapsed() > options.max_seconds) {
        s.time_limit_hit = true;
        break;
      }
    }
    folded = find_folds(fans, directions);
    s.folded_after = count(folded);
    if (s.folded_after < best_folded) {
      best_folded = s.folded_after;
      best = directions;
      stalled = 0;
    } else {
      ++stalled;
    }
  }
  // Global stage, when the local rounds leave folds (whole limbs folded onto the body, whose
  // fixed ring cannot hold them): every surfel is relaxed, the sphere has no boundary, and the
  // collapse of the centroid iteration to a point is prevented by re-centring the directions
  // after every sweep, d <- normalize(d - mean d): the approximate Möbius normalisation of
  // Gu, Wang, Chan, Thompson, Yau 2004 ("Genus zero surface conformal mapping and its
  // application to brain surface mapping"). The limit is not one-to-one in general (its
  // weights come from local fans, not one triangulation), so it only counts where it lowers
  // the fold count, and it stops at the first check without folds.
  if (best_folded > 0 && options.global_sweeps > 0 && !s.time_limit_hit) {
    directions = best;
    int checks_without_gain = 0;
    for (int sweep = 1; sweep <= options.global_sweeps; ++sweep) {
      for (std::uint32_t i = 0; i < n; ++i) relax(i, options.global_over_relaxation);
      Vec3 mean{0.0};
      for (const Vec3& d : directions) mean += d;
      mean /= double(n);
      for (Vec3& d : directions) d = glm::normalize(d - mean);
      ++s.sweeps;
      ++s.global_sweeps;
      if (sweep % options.global_check_every == 0 || sweep == options.global_sweeps) {
        check_interrupt(interrupter, 100.0 * double(sweep) / double(options.global_sweeps));
        const std::size_t folds = count(find_folds(fans, directions));
        if (folds < best_folded) {
          best_folded = folds;
          best = directions;
          checks_without_gain = 0;
        } else if (++checks_without_gain >= options.global_patience) {
          break; // converged to a map that keeps its folds (e.g. creases the fans misread)
        }
        if (folds == 0) break;
        if (elapsed() > options.max_seconds) {
          s.time_limit_hit = true;
          break;
        }
      }
    }
  }
  // The earliest state with the fewest folded surfels (the input itself if no round helped).
  directions = std::move(best);
  s.folded_after = best_folded;
  for (std::size_t i = 0; i < n; ++i) s.moved += directions[i] != input[i] ? 1 : 0;
  s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return s;
}

} // namespace levelset::mapping
