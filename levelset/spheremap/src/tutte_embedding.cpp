// Convex-combination embedding of the surface fans, lifted to the sphere. See tutte_embedding.h.
#include "levelset/spheremap/tutte_embedding.h"
#include "levelset/base/error.h"

#include "levelset/spheremap/parameterization.h"
#include "sphere_detail.h"
#include "levelset/surfelgraph/surfel_graph.h"

#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace levelset::spheremap {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The surfel sent to infinity: the nearest to the centre whose ring is a closed cycle of
/// graph edges going all the way round (it becomes the fixed convex boundary). Near the
/// centre is best: a surfel at a limb's tip would crowd the rest of the model into the
/// fixed ring's neighbourhood.
std::size_t choose_pole(const surfelgraph::SurfelGraph& g, const std::vector<Vec3>& positions, const Vec3& center) {
  auto adjacent = [&](std::uint32_t a, std::uint32_t b) {
    for (std::uint32_t k = g.offsets[a]; k < g.offsets[a + 1]; ++k)
      if (g.members[k] == b) return true;
    return false;
  };
  std::size_t best = g.size();
  double best_distance = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const std::uint32_t m = g.offsets[i + 1] - g.offsets[i];
    if (m < 3) continue;
    const double distance = glm::length(positions[i] - center);
    if (best != g.size() && distance >= best_distance) continue;
    bool cycle = true;
    for (std::uint32_t k = 0; k < m && cycle; ++k)
      cycle = adjacent(g.members[g.offsets[i] + k], g.members[g.offsets[i] + (k + 1) % m]);
    if (cycle) best = i, best_distance = distance;
  }
  if (best == g.size()) throw internal_error("Tutte embedding: no surfel has a closed ring of neighbours");
  return best;
}

/// A conformal map of the unit sphere that spreads the points around `axis` (k > 1): through
/// the stereographic projection from -axis, a scaling of the plane by k, and back.
struct Boost {
  Vec3 e1, e2, e3; // e3 = -axis
  double k;
  Boost(const Vec3& axis, double scale) : e1(orthogonal(-axis)), e3(-axis), k(scale) {
    e2 = glm::cross(e3, e1);
  }
  [[nodiscard]] Vec3 operator()(const Vec3& x) const {
    const double a = glm::dot(x, e1), b = glm::dot(x, e2), c = glm::dot(x, e3);
    if (c >= 1.0) return x; // the projection centre stays where it is
    const double px = k * a / (1.0 - c), py = k * b / (1.0 - c);
    const double r2 = px * px + py * py;
    return (2.0 * px / (r2 + 1.0)) * e1 + (2.0 * py / (r2 + 1.0)) * e2 + ((r2 - 1.0) / (r2 + 1.0)) * e3;
  }
};

/// Möbius balancing: boosts along the centroid until the directions' centroid is (nearly) the
/// centre; each boost's scale by golden-section search on log k.
void balance(std::vector<Vec3>& d, Interrupter* interrupter, TutteStats& stats) {
  constexpr int kMaxIterations = 50;
  constexpr double kTolerance = 1e-6;
  auto boosted_offset = [&](const Boost& boost) {
    Vec3 sum(0.0);
    for (const Vec3& x : d) sum += boost(x);
    return glm::length(sum) / double(d.size());
  };
  for (int it = 0; it < kMaxIterations; ++it) {
    check_interrupt(interrupter, 50.0 + 50.0 * it / kMaxIterations);
    const Vec3 c = centroid(d);
    const double offset = glm::length(c);
    stats.centroid_offset = offset;
    if (!(offset > kTolerance)) return;
    const Vec3 axis = c / offset;
    double lo = 0.0, hi = 30.0; // log k
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    double f1 = boosted_offset(Boost(axis, std::exp(m1))), f2 = boosted_offset(Boost(axis, std::exp(m2)));
    for (int s = 0; s < 60 && hi - lo > 1e-9; ++s) {
      if (f1 < f2) {
        hi = m2, m2 = m1, f2 = f1;
        m1 = hi - g * (hi - lo);
        f1 = boosted_offset(Boost(axis, std::exp(m1)));
      } else {
        lo = m1, m1 = m2, f1 = f2;
        m2 = lo + g * (hi - lo);
        f2 = boosted_offset(Boost(axis, std::exp(m2)));
      }
    }
    const Boost boost(axis, std::exp(0.5 * (lo + hi)));
    if (!(boosted_offset(boost) < offset)) return;
    for (Vec3& x : d) x = boost(x);
    ++stats.balance_iterations;
    stats.centroid_offset = glm::length(centroid(d));
  }
}

} // namespace

namespace detail {

void align_with_model(std::vector<Vec3>& d, const std::vector<Vec3>& positions, const Vec3& center) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Vec3 r = positions[i] - center;
    const double len = glm::length(r);
    const Vec3 radial = len > 0.0 ? r / len : Vec3(0.0);
    h += Eigen::Vector3d(d[i].x, d[i].y, d[i].z) * Eigen::Vector3d(radial.x, radial.y, radial.z).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixV() * fix * svd.matrixU().transpose();
  for (Vec3& x : d) {
    const Eigen::Vector3d y = r * Eigen::Vector3d(x.x, x.y, x.z);
    x = glm::normalize(Vec3(y.x(), y.y(), y.z()));
  }
}

} // namespace detail

std::vector<Vec3> tutte_directions(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                   const Vec3& center, Interrupter* interrupter, TutteStats* stats) {
  const surfelgraph::SurfaceFans fans = surfelgraph::build_surface_fans(positions, normals, {}, interrupter);
  return tutte_directions(fans, positions, normals, center, interrupter, stats);
}

std::vector<Vec3> tutte_directions(const surfelgraph::SurfaceFans& fans, const std::vector<Vec3>& positions,
                                   const std::vector<Vec3>& normals, const Vec3& center, Interrupter* interrupter,
                                   TutteStats* stats_out, const surfelgraph::PlanarSurfelGraph* prebuilt) {
  const std::size_t n = positions.size();
  if (normals.size() != n || fans.size() != n)
    throw usage_error("Tutte embedding: " + std::to_string(n) + " positions but " +
                                std::to_string(normals.size()) + " normals and " + std::to_string(fans.size()) +
                                " fans");
  if (n < 4) throw usage_error("Tutte embedding: fewer than 4 surfels");
  TutteStats stats;
  const auto t0 = Clock::now();
  if (interrupter != nullptr) interrupter->start("tutte embedding");
  surfelgraph::PlanarSurfelGraph built;
  if (prebuilt == nullptr)
    built.graph = surfelgraph::planar_surfel_graph(fans, positions, normals, interrupter, built.stats);
  else if (prebuilt->graph.size() != n)
    throw usage_error("Tutte embedding: a graph of " + std::to_string(prebuilt->graph.size()) + " surfels for " +
                      std::to_string(n));
  const surfelgraph::SurfelGraph& graph = prebuilt != nullptr ? prebuilt->graph : built.graph;
  const surfelgraph::SurfelGraphStats& graph_stats = prebuilt != nullptr ? prebuilt->stats : built.stats;
  stats.candidate_edges = graph_stats.candidate_edges;
  stats.crossing_edges = graph_stats.crossing_edges;
  stats.twisted_edges = graph_stats.twisted_edges;
  stats.reordered_rings = graph_stats.reordered_rings;
  stats.handle_cuts = graph_stats.handle_cuts;
  stats.cut_edges = graph_stats.cut_edges;
  stats.chords = graph_stats.chords;
  stats.normal_flips = graph_stats.normal_flips;
  stats.delaunay_flips = graph_stats.delaunay_flips;
  stats.edges = graph_stats.edges;
  stats.faces = graph_stats.faces;
  stats.seconds_graph = seconds_since(t0);
  const auto t_solve = Clock::now();
  const std::size_t pole = choose_pole(graph, positions, center);
  stats.pole = pole;

  // The pole's ring on the unit circle, in ring order.
  constexpr std::int64_t kFree = -1, kFixed = -2, kPole = -3;
  std::vector<std::int64_t> column(n, kFree);
  std::vector<double> plane_x(n, 0.0), plane_y(n, 0.0);
  column[pole] = kPole;
  const std::size_t ring = graph.offsets[pole + 1] - graph.offsets[pole];
  for (std::size_t k = 0; k < ring; ++k) {
    const std::size_t j = graph.members[graph.offsets[pole] + k];
    const double angle = 2.0 * std::numbers::pi * double(k) / double(ring);
    column[j] = kFixed;
    plane_x[j] = std::cos(angle);
    plane_y[j] = std::sin(angle);
  }
  // Surfels with no path to the ring would make the system singular: they stay at the
  // plane's origin (the fold test flags them).
  std::vector<std::uint8_t> reached(n, 0);
  std::vector<std::size_t> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (column[i] == kFixed) reached[i] = 1, queue.push_back(i);
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::size_t i = queue[q];
    for (std::uint32_t k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k) {
      const std::size_t j = graph.members[k];
      if (!reached[j] && column[j] != kPole) reached[j] = 1, queue.push_back(j);
    }
  }
  std::int64_t unknowns = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (column[i] == kFree) {
      if (reached[i])
        column[i] = unknowns++;
      else
        ++stats.unreachable;
    }
  stats.unknowns = std::size_t(unknowns);

  // One convex-combination solve per set of ring weights (the same sparsity every time),
  // lifted to the sphere by the inverse stereographic projection from the north pole. The
  // ring's order fixes the orientation only up to a mirror: the consensus triangles
  // (counter-clockwise seen from outside) are made positive by majority, and the number left
  // negative is returned.
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  bool analysed = false;
  auto embed = [&](const std::vector<double>& weights, std::vector<Vec3>& d) {
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(graph.members.size() + std::size_t(unknowns));
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, 2);
    for (std::size_t i = 0; i < n; ++i) {
      const std::int64_t row = column[i];
      if (row < 0) continue;
      double total = 0.0; // without the pole, which is at infinity
      for (std::uint32_t k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k)
        if (graph.members[k] != pole) total += weights[k];
      entries.emplace_back(row, row, 1.0);
      for (std::uint32_t k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k) {
        const std::size_t j = graph.members[k];
        if (j == pole) continue;
        const double w = weights[k] / total;
        if (column[j] >= 0) {
          entries.emplace_back(row, column[j], -w);
        } else { // fixed on the circle, or unreachable (at the origin)
          rhs(row, 0) += w * plane_x[j];
          rhs(row, 1) += w * plane_y[j];
        }
      }
    }
    Eigen::SparseMatrix<double> system(unknowns, unknowns);
    system.setFromTriplets(entries.begin(), entries.end());
    system.makeCompressed();
    if (!analysed) lu.analyzePattern(system), analysed = true;
    lu.factorize(system);
    if (lu.info() != Eigen::Success)
      throw internal_error("Tutte embedding: the linear system of " + std::to_string(unknowns) +
                               " surfels cannot be factored (" + lu.lastErrorMessage() + ")");
    const Eigen::MatrixXd solution = lu.solve(rhs);
    d.assign(n, Vec3(0.0, 0.0, 1.0)); // the pole's
    for (std::size_t i = 0; i < n; ++i) {
      if (i == pole) continue;
      const double x = column[i] >= 0 ? solution(column[i], 0) : plane_x[i];
      const double y = column[i] >= 0 ? solution(column[i], 1) : plane_y[i];
      const double r2 = x * x + y * y;
      d[i] = Vec3(2.0 * x / (r2 + 1.0), 2.0 * y / (r2 + 1.0), (r2 - 1.0) / (r2 + 1.0));
    }
    std::size_t positive = 0, negative = 0;
    for (const auto& t : fans.consensus) {
      const double det = detail::spherical_orientation(d[t[0]], d[t[1]], d[t[2]]);
      positive += det > 0.0, negative += det <= 0.0;
    }
    if (negative > positive)
      for (Vec3& x : d) x.y = -x.y;
    return std::min(positive, negative);
  };
  check_interrupt(interrupter, 5.0);
  // Cotangent weights first (nearer conformal); the mean value weights where they fold less.
  std::vector<Vec3> d;
  stats.folded_cotangent = embed(graph.cotangent_weights, d);
  if (stats.folded_cotangent > 0) {
    std::vector<Vec3> d_mean_value;
    stats.folded_mean_value = embed(graph.weights, d_mean_value);
    if (stats.folded_mean_value < stats.folded_cotangent) d = std::move(d_mean_value), stats.cotangent = false;
  }
  stats.seconds_solve = seconds_since(t_solve);
  check_interrupt(interrupter, 50.0);

  const auto t1 = Clock::now();
  balance(d, interrupter, stats);
  detail::align_with_model(d, positions, center);
  stats.seconds_balance = seconds_since(t1);
  if (interrupter != nullptr) interrupter->end();
  if (stats_out != nullptr) *stats_out = stats;
  return d;
}

} // namespace levelset::spheremap
