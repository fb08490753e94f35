// Fold-over repair on the sphere: Tutte-like relaxation of the folded regions with a fixed
// ring around them, then of the whole sphere. See repair.h.
#include "levelset/spheremap/repair.h"

#include "levelset/base/error.h"
#include "levelset/spheremap/quality.h"
#include "sphere_detail.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace levelset::spheremap {
namespace {

using Clock = std::chrono::steady_clock;
using surfelgraph::SurfaceFans;

using detail::valid_direction;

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

} // namespace

RepairStats repair_foldovers(const SurfaceFans& fans, std::vector<Vec3>& directions, const RepairOptions& options,
                             Interrupter* interrupter) {
  const auto t0 = Clock::now();
  const std::size_t n = fans.size();
  if (directions.size() != n)
    throw bad_input("repair: " + std::to_string(n) + " fans but " + std::to_string(directions.size()) +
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
  auto budget_left = [&]() {
    if (s.updates < options.max_updates) return true;
    s.budget_spent = true;
    return false;
  };
  // The relaxed region never covers more than a third of the surfels: it needs a fixed boundary
  // (on the whole sphere the centroid iteration collapses to a point, and a region with a
  // small boundary shrinks towards it).
  const std::size_t max_region = n / 3;

  // One Gauss–Seidel update of surfel i (over-relaxed by omega, along the chord); returns how
  // far it moved (chord length).
  auto relax = [&](std::uint32_t i, double omega = 1.0) {
    ++s.updates;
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
    if (!budget_left()) break;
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
      if (largest < options.tolerance || !budget_left()) break;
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
  if (best_folded > 0 && options.global_sweeps > 0 && !s.budget_spent) {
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
        const std::size_t folds = count_folds(fans, directions);
        if (folds < best_folded) {
          best_folded = folds;
          best = directions;
          checks_without_gain = 0;
        } else if (++checks_without_gain >= options.global_patience) {
          break; // converged to a map that keeps its folds (e.g. creases the fans misread)
        }
        if (folds == 0 || !budget_left()) break;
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

} // namespace levelset::spheremap
