// Edge flips of the surfel graph's triangulation. See edge_flips.h.
#include "edge_flips.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>

namespace levelset::surfelgraph::detail {
namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

/// The edge (i, j) and the apexes of its triangles (i, j, a) and (i, b, j) (rings counter-clockwise).
struct EdgePair {
  std::uint32_t i, j, a, b;
};

/// Flips every edge for which `better(pair)` holds until none is left, each flip replacing the
/// edge (i, j) by (a, b); `flipped(pair)` is called after each. Skipped where the new edge is
/// one already or where an end would be left with fewer than `min_degree` neighbours. Stops
/// after `max_flips` (a guard: both criteria decrease a bounded quantity).
template <typename Better, typename Flipped>
std::size_t flip_while(Rings& rings, std::size_t min_degree, std::size_t max_flips, Interrupter* interrupter,
                       Better&& better, Flipped&& flipped) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> stack;
  for (std::size_t i = 0; i < rings.size(); ++i)
    for (std::uint32_t j : rings[i])
      if (i < j) stack.emplace_back(std::uint32_t(i), j);
  std::size_t flips = 0, popped = 0;
  while (!stack.empty() && flips < max_flips) {
    if ((++popped & 0xffff) == 0) check_interrupt(interrupter, 48.0);
    const auto [i, j] = stack.back();
    stack.pop_back();
    const std::size_t k = slot(rings, i, j), m = rings[i].size();
    if (k == m || m <= min_degree || rings[j].size() <= min_degree) continue;
    const EdgePair pair{i, j, rings[i][(k + 1) % m], rings[i][(k + m - 1) % m]};
    if (pair.a == pair.b || adjacent(rings, pair.a, pair.b) || !better(pair)) continue;
    drop_member(rings, i, j);
    drop_member(rings, j, i);
    // In a's ring i comes right before j, in b's ring j right before i: the new edge goes between.
    rings[pair.a].insert(rings[pair.a].begin() + std::ptrdiff_t(slot(rings, pair.a, j)), pair.b);
    rings[pair.b].insert(rings[pair.b].begin() + std::ptrdiff_t(slot(rings, pair.b, i)), pair.a);
    flipped(pair);
    ++flips;
    for (const auto& e : {std::pair{i, pair.a}, std::pair{pair.a, j}, std::pair{j, pair.b}, std::pair{pair.b, i}})
      stack.push_back(e);
  }
  return flips;
}

std::size_t edge_count(const Rings& rings) {
  std::size_t darts = 0;
  for (const auto& r : rings) darts += r.size();
  return darts / 2;
}

/// How far the triangle (p, q, r) is from its surfels' tangent planes: 3 - sum of n_t . n_v;
/// infinite if it faces against their normals.
double normal_misfit(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals, std::uint32_t p,
                     std::uint32_t q, std::uint32_t r) {
  const Vec3 cross = glm::cross(positions[q] - positions[p], positions[r] - positions[p]);
  const double length = glm::length(cross);
  if (!(length > 0.0) || !(glm::dot(cross, normals[p] + normals[q] + normals[r]) > 0.0))
    return std::numeric_limits<double>::infinity();
  const Vec3 n = cross / length;
  return 3.0 - glm::dot(n, glm::normalize(normals[p])) - glm::dot(n, glm::normalize(normals[q])) -
         glm::dot(n, glm::normalize(normals[r]));
}

} // namespace

double EdgeLengths::operator()(std::uint32_t a, std::uint32_t b) const {
  const auto it = intrinsic_.find(edge_key(a, b));
  return it != intrinsic_.end() ? it->second : glm::length(positions_[a] - positions_[b]);
}

void EdgeLengths::set(std::uint32_t a, std::uint32_t b, double length) { intrinsic_[edge_key(a, b)] = length; }

void EdgeLengths::erase(std::uint32_t a, std::uint32_t b) { intrinsic_.erase(edge_key(a, b)); }

double cotangent_facing(double opposite, double b, double c) {
  // Heron's area in Kahan's stable form (sides sorted x >= y >= z).
  std::array<double, 3> s{opposite, b, c};
  std::sort(s.begin(), s.end(), std::greater<>());
  const auto [x, y, z] = s;
  const double product = (x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z));
  const double four_area = std::sqrt(std::max(product, 0.0));
  return (b * b + c * c - opposite * opposite) / std::max(four_area, 1e-300);
}

std::size_t fit_edges_to_normals(Rings& rings, const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                 Interrupter* interrupter) {
  // Pairs fitting within about 2 degrees are left as they are (noise, not a bend). Each flip
  // lowers the total misfit, so the loop ends; the guard is for rounding.
  constexpr double kFits = 1e-3;
  auto misfit = [&](std::uint32_t p, std::uint32_t q, std::uint32_t r) { return normal_misfit(positions, normals, p, q, r); };
  return flip_while(
      rings, 4, 8 * edge_count(rings), interrupter,
      [&](const EdgePair& e) {
        const double now = misfit(e.i, e.j, e.a) + misfit(e.i, e.b, e.j);
        return now > kFits && misfit(e.i, e.b, e.a) + misfit(e.j, e.a, e.b) < now;
      },
      [](const EdgePair&) {});
}

std::size_t intrinsic_delaunay_flips(Rings& rings, EdgeLengths& lengths, Interrupter* interrupter) {
  return flip_while(
      rings, 3, 50 * edge_count(rings) + 1000, interrupter,
      [&](const EdgePair& e) {
        const double lij = lengths(e.i, e.j);
        return cotangent_facing(lij, lengths(e.i, e.a), lengths(e.j, e.a)) +
                   cotangent_facing(lij, lengths(e.i, e.b), lengths(e.j, e.b)) <
               -1e-12;
      },
      [&](const EdgePair& e) {
        // The other diagonal in the unfolded pair: i at the origin, j on the x axis, a above, b below.
        const double lij = lengths(e.i, e.j), lia = lengths(e.i, e.a), lja = lengths(e.j, e.a),
                     lib = lengths(e.i, e.b), ljb = lengths(e.j, e.b);
        const double xa = (lia * lia - lja * lja + lij * lij) / (2.0 * lij);
        const double xb = (lib * lib - ljb * ljb + lij * lij) / (2.0 * lij);
        const double ya = std::sqrt(std::max(lia * lia - xa * xa, 0.0));
        const double yb = -std::sqrt(std::max(lib * lib - xb * xb, 0.0));
        lengths.erase(e.i, e.j);
        lengths.set(e.a, e.b, std::hypot(xa - xb, ya - yb));
      });
}

} // namespace levelset::surfelgraph::detail
