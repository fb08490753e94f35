// Second evolution by the field lines of a harmonic field between the surface and an outer
// sphere. See harmonic_projection.h.
#include "levelset/spheremap/harmonic_projection.h"
#include "levelset/base/error.h"

#include "levelset/numerics/level_set.h"
#include "levelset/base/parallel.h"
#include "levelset/numerics/surfel_sdf.h"
#include "levelset/numerics/trilinear.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace levelset::spheremap {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Dense node indexing of the solve grid.
struct DenseGrid {
  numerics::GridGeometry geometry;
  std::int64_t nx = 0, ny = 0, nz = 0;
  std::array<std::int64_t, 6> neighbour{}; ///< linear offsets of the six axis neighbours

  explicit DenseGrid(const numerics::GridGeometry& g) : geometry(g), nx(g.dims.x), ny(g.dims.y), nz(g.dims.z) {
    neighbour = {1, -1, nx, -nx, nx * ny, -nx * ny};
  }
  [[nodiscard]] std::int64_t size() const { return nx * ny * nz; }
  [[nodiscard]] numerics::Index3 node(std::int64_t id) const {
    return {int(id % nx), int((id / nx) % ny), int(id / (nx * ny))};
  }
  [[nodiscard]] std::int64_t id(int i, int j, int k) const { return (std::int64_t(k) * ny + j) * nx + i; }
};

/// Deterministic parallel sum over `count` items: fixed chunks, summed in order, so the result
/// does not depend on the thread count.
template <typename Term>
double chunked_sum(std::int64_t count, Term&& term) {
  constexpr std::int64_t chunk = 4096;
  const std::int64_t chunks = (count + chunk - 1) / chunk;
  std::vector<double> partial(std::size_t(chunks), 0.0);
  parallel_for(0, chunks, 1, [&](std::int64_t c) {
    double s = 0.0;
    const std::int64_t end = std::min(count, (c + 1) * chunk);
    for (std::int64_t m = c * chunk; m < end; ++m) s += term(m);
    partial[std::size_t(c)] = s;
  });
  double total = 0.0;
  for (double s : partial) total += s;
  return total;
}

/// The discrete problem: unknown nodes (phi > 0 inside the outer sphere), their diagonal and
/// right-hand side. Off-diagonals are -1 between neighbouring unknowns (the equation is
/// scaled by h^2); a neighbour across a boundary adds 1/theta to the diagonal and
/// value/theta to the right-hand side, theta the boundary's fraction of the edge.
struct LaplaceSystem {
  std::vector<std::int64_t> unknowns; ///< node ids
  std::vector<double> diagonal;       ///< per unknown
  std::vector<double> rhs;            ///< per unknown
};

constexpr double kMinEdgeFraction = 1e-4; // keeps the diagonal bounded when a node sits on a boundary

LaplaceSystem assemble(const DenseGrid& grid, const std::vector<double>& phi, const std::vector<double>& rho,
                       const std::vector<std::uint8_t>& inside_domain) {
  LaplaceSystem sys;
  for (std::int64_t id = 0; id < grid.size(); ++id)
    if (inside_domain[std::size_t(id)]) sys.unknowns.push_back(id);
  const std::int64_t m = std::int64_t(sys.unknowns.size());
  sys.diagonal.assign(std::size_t(m), 0.0);
  sys.rhs.assign(std::size_t(m), 0.0);
  parallel_for(0, m, 1024, [&](std::int64_t u) {
    const std::int64_t id = sys.unknowns[std::size_t(u)];
    double diag = 0.0, b = 0.0;
    for (std::int64_t off : grid.neighbour) {
      const std::int64_t j = id + off;
      if (inside_domain[std::size_t(j)]) {
        diag += 1.0;
        continue;
      }
      // Which boundary the edge crosses: the surface (u = 0) where phi changed sign, else the sphere (u = 1).
      const bool surface = phi[std::size_t(j)] <= 0.0;
      const double a = surface ? phi[std::size_t(id)] : rho[std::size_t(id)];
      const double c = surface ? phi[std::size_t(j)] : rho[std::size_t(j)];
      const double theta = std::max(a / (a - c), kMinEdgeFraction);
      diag += 1.0 / theta;
      if (!surface) b += 1.0 / theta;
    }
    sys.diagonal[std::size_t(u)] = diag;
    sys.rhs[std::size_t(u)] = b;
  });
  return sys;
}

/// Jacobi-preconditioned conjugate gradients on the matrix-free system. `x` holds one value
/// per grid node (zero off the unknowns, which makes the off-diagonal sum a plain 6-neighbour
/// sum) and comes in with the initial guess.
void solve(const DenseGrid& grid, const LaplaceSystem& sys, std::vector<double>& x, const HarmonicOptions& options,
           Interrupter* interrupter, HarmonicStats& stats) {
  const std::int64_t m = std::int64_t(sys.unknowns.size());
  const std::size_t count = sys.unknowns.size();
  std::vector<double> r(count), z(count), ap(count);
  std::vector<double> p(x.size(), 0.0); // node-indexed, like x
  auto apply = [&](const std::vector<double>& v, std::int64_t u) {
    const std::int64_t id = sys.unknowns[std::size_t(u)];
    double s = sys.diagonal[std::size_t(u)] * v[std::size_t(id)];
    for (std::int64_t off : grid.neighbour) s -= v[std::size_t(id + off)];
    return s;
  };
  const double b_norm = std::sqrt(chunked_sum(m, [&](std::int64_t u) { return sys.rhs[std::size_t(u)] * sys.rhs[std::size_t(u)]; }));
  if (!(b_norm > 0.0)) throw internal_error("harmonic projection: the outer sphere touches no grid edge");
  double rz = chunked_sum(m, [&](std::int64_t u) {
    r[std::size_t(u)] = sys.rhs[std::size_t(u)] - apply(x, u);
    z[std::size_t(u)] = r[std::size_t(u)] / sys.diagonal[std::size_t(u)];
    p[std::size_t(sys.unknowns[std::size_t(u)])] = z[std::size_t(u)];
    return r[std::size_t(u)] * z[std::size_t(u)];
  });
  double r_norm = std::sqrt(chunked_sum(m, [&](std::int64_t u) { return r[std::size_t(u)] * r[std::size_t(u)]; }));
  const double r0 = std::max(r_norm, b_norm * options.tolerance);
  int it = 0;
  for (; it < options.max_iterations && r_norm > options.tolerance * b_norm; ++it) {
    if (it % 16 == 0)
      check_interrupt(interrupter, 100.0 * std::log(r0 / std::max(r_norm, 1e-300)) / std::log(1.0 / options.tolerance));
    const double pap = chunked_sum(m, [&](std::int64_t u) {
      ap[std::size_t(u)] = apply(p, u);
      return p[std::size_t(sys.unknowns[std::size_t(u)])] * ap[std::size_t(u)];
    });
    const double alpha = rz / pap;
    const double rz_new = chunked_sum(m, [&](std::int64_t u) {
      x[std::size_t(sys.unknowns[std::size_t(u)])] += alpha * p[std::size_t(sys.unknowns[std::size_t(u)])];
      r[std::size_t(u)] -= alpha * ap[std::size_t(u)];
      z[std::size_t(u)] = r[std::size_t(u)] / sys.diagonal[std::size_t(u)];
      return r[std::size_t(u)] * z[std::size_t(u)];
    });
    const double beta = rz_new / rz;
    rz = rz_new;
    parallel_for(0, m, 4096, [&](std::int64_t u) {
      const std::size_t id = std::size_t(sys.unknowns[std::size_t(u)]);
      p[id] = z[std::size_t(u)] + beta * p[id];
    });
    r_norm = std::sqrt(chunked_sum(m, [&](std::int64_t u) { return r[std::size_t(u)] * r[std::size_t(u)]; }));
  }
  stats.iterations = it;
  stats.relative_residual = r_norm / b_norm;
  if (r_norm > options.tolerance * b_norm)
    throw internal_error("harmonic projection: conjugate gradients did not converge in " +
                             std::to_string(options.max_iterations) + " iterations (relative residual " +
                             std::to_string(stats.relative_residual) + ")");
}

/// Extends u past both boundaries, linearly in the distance to the boundary: a node j outside
/// the domain within two nodes of it gets u_b + d_j g, with d = phi at the surface (u_b = 0)
/// and -rho at the sphere (u_b = 1), and g the mean normal derivative (u_k - u_b) / d_k of the
/// domain nodes k around it at least half a voxel from the boundary.
void extend_past_boundaries(const DenseGrid& grid, const std::vector<double>& phi, const std::vector<double>& rho,
                            const std::vector<std::uint8_t>& inside_domain, std::vector<double>& u) {
  const double h = grid.geometry.spacing;
  std::vector<double> extended(u.size());
  parallel_for(0, grid.size(), 4096, [&](std::int64_t id) {
    const std::size_t s = std::size_t(id);
    extended[s] = u[s];
    if (inside_domain[s]) return;
    const bool surface = phi[s] <= 0.0;
    const double boundary_value = surface ? 0.0 : 1.0;
    const double d = surface ? phi[s] : -rho[s];
    extended[s] = boundary_value;
    const numerics::Index3 c = grid.node(id);
    double g_sum = 0.0;
    int g_count = 0;
    for (int dk = -2; dk <= 2; ++dk)
      for (int dj = -2; dj <= 2; ++dj)
        for (int di = -2; di <= 2; ++di) {
          const numerics::Index3 q = c + numerics::Index3(di, dj, dk);
          if (!grid.geometry.contains(q)) continue;
          const std::size_t k = std::size_t(grid.id(q.x, q.y, q.z));
          if (!inside_domain[k]) continue;
          const double dk_dist = surface ? phi[k] : -rho[k];
          if (std::abs(dk_dist) < 0.5 * h) continue;
          g_sum += (u[k] - boundary_value) / dk_dist;
          ++g_count;
        }
    if (g_count > 0) extended[s] = boundary_value + d * (g_sum / g_count);
  });
  u = std::move(extended);
}

/// Central-difference node gradients (one-sided on the grid's faces).
std::vector<glm::vec3> node_gradients(const DenseGrid& grid, const std::vector<double>& u) {
  std::vector<glm::vec3> grad(u.size());
  const double h = grid.geometry.spacing;
  parallel_for(0, grid.size(), 4096, [&](std::int64_t id) {
    const numerics::Index3 c = grid.node(id);
    glm::dvec3 gr(0.0);
    for (int a = 0; a < 3; ++a) {
      const int n = grid.geometry.dims[a];
      const int lo = std::max(c[a] - 1, 0), hi = std::min(c[a] + 1, n - 1);
      if (hi == lo) continue;
      numerics::Index3 ql = c, qh = c;
      ql[a] = lo;
      qh[a] = hi;
      gr[a] = (u[std::size_t(grid.id(qh.x, qh.y, qh.z))] - u[std::size_t(grid.id(ql.x, ql.y, ql.z))]) /
              (double(hi - lo) * h);
    }
    grad[std::size_t(id)] = glm::vec3(gr);
  });
  return grad;
}

/// Trilinear interpolation of the node gradients at a world point (clamped to the grid).
glm::dvec3 interpolate_gradient(const DenseGrid& grid, const std::vector<glm::vec3>& grad, const Vec3& p) {
  const Vec3 q = glm::clamp(grid.geometry.world_to_index(p), Vec3(0.0), Vec3(grid.geometry.dims - numerics::Index3(1)));
  return numerics::trilinear<glm::dvec3>(q, [&](const numerics::Index3& n) { return glm::dvec3(grad[std::size_t(grid.id(n.x, n.y, n.z))]); });
}

} // namespace

std::vector<Vec3> harmonic_directions(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                      const std::vector<double>& radii, const Vec3& center,
                                      const HarmonicOptions& options, Interrupter* interrupter,
                                      HarmonicStats* stats_out) {
  if (positions.empty()) throw usage_error("harmonic projection: no surfels");
  if (normals.size() != positions.size() || radii.size() != positions.size())
    throw usage_error("harmonic projection: positions, normals and radii differ in count");
  // About 64 bytes per grid node (phi, rho, u, the search direction, the gradients, the
  // solver's vectors): 512 cells need 9 GB, the default 128 about 160 MB.
  constexpr int max_resolution = HarmonicOptions::kMaxResolution;
  if (options.resolution < 8 || options.resolution > max_resolution)
    throw usage_error("harmonic projection: resolution must be in [8, " + std::to_string(max_resolution) +
                                "]");
  if (!(options.outer_radius_scale > 1.0))
    throw usage_error("harmonic projection: the outer sphere must be larger than the model");
  if (!(options.step_voxels > 0.0) || !(options.tolerance > 0.0) || options.max_iterations < 1)
    throw usage_error("harmonic projection: step, tolerance and iteration limit must be positive");
  HarmonicStats stats;

  double r_max = 0.0;
  for (const Vec3& x : positions) r_max = std::max(r_max, glm::length(x - center));
  if (!(r_max > 0.0)) throw bad_input("harmonic projection: all surfels sit at the centre");
  const double r_out = options.outer_radius_scale * r_max;
  const int pad = 3; // nodes beyond the sphere: the extension and the gradient stencils
  numerics::GridGeometry geometry;
  geometry.spacing = 2.0 * r_out / options.resolution;
  geometry.dims = numerics::Index3(options.resolution + 1 + 2 * pad);
  geometry.origin = center - Vec3(r_out + pad * geometry.spacing);
  const DenseGrid grid(geometry);
  stats.grid = geometry;
  const double h = geometry.spacing;

  auto t0 = Clock::now();
  const numerics::SurfelSdf sdf(positions, normals, radii);
  const numerics::LevelSetD level_set = numerics::LevelSetD::from_source(geometry, 3.0, sdf, interrupter);
  std::vector<double> phi(std::size_t(grid.size())), rho(std::size_t(grid.size()));
  std::vector<std::uint8_t> inside_domain(std::size_t(grid.size()));
  std::vector<double> u(std::size_t(grid.size()), 0.0);
  parallel_for(0, grid.size(), 4096, [&](std::int64_t id) {
    const std::size_t s = std::size_t(id);
    const numerics::Index3 ijk = grid.node(id);
    phi[s] = level_set.value(ijk);
    rho[s] = r_out - glm::length(geometry.node_to_world(ijk) - center);
    inside_domain[s] = phi[s] > 0.0 && rho[s] > 0.0;
    // Initial guess: 0 on the surface, 1 on the sphere.
    if (inside_domain[s]) u[s] = phi[s] / (phi[s] + rho[s]);
  });
  stats.seconds_sdf = seconds_since(t0);

  t0 = Clock::now();
  if (interrupter != nullptr) interrupter->start("harmonic field");
  const LaplaceSystem system = assemble(grid, phi, rho, inside_domain);
  stats.unknowns = system.unknowns.size();
  solve(grid, system, u, options, interrupter, stats);
  extend_past_boundaries(grid, phi, rho, inside_domain, u);
  const std::vector<glm::vec3> grad = node_gradients(grid, u);
  if (interrupter != nullptr) interrupter->end();
  stats.seconds_solve = seconds_since(t0);

  // Field lines, RK4 in arc length, until 1.5 voxels short of the outer sphere, where the
  // field is radial; the direction from the centre is then the surfel's.
  t0 = Clock::now();
  if (interrupter != nullptr) interrupter->start("field lines");
  const double r_stop = r_out - 1.5 * h;
  const double step = options.step_voxels * h;
  const std::int64_t max_steps = std::int64_t(std::ceil(8.0 * r_out / step));
  std::vector<Vec3> directions(positions.size());
  std::vector<std::uint8_t> stalled(positions.size(), 0);
  auto unit_field = [&](const Vec3& p, bool& ok) {
    const glm::dvec3 g = interpolate_gradient(grid, grad, p);
    const double len = glm::length(g);
    ok = ok && len > 0.0 && std::isfinite(len);
    return ok ? g / len : glm::dvec3(0.0);
  };
  const std::int64_t n = std::int64_t(positions.size());
  const std::int64_t block = 4096;
  for (std::int64_t begin = 0; begin < n; begin += block) {
    check_interrupt(interrupter, 100.0 * double(begin) / double(n));
    parallel_for(begin, std::min(n, begin + block), 64, [&](std::int64_t i) {
      Vec3 x = positions[std::size_t(i)];
      bool ok = true;
      std::int64_t s = 0;
      for (; s < max_steps && glm::length(x - center) < r_stop; ++s) {
        const Vec3 k1 = unit_field(x, ok);
        const Vec3 k2 = unit_field(x + 0.5 * step * k1, ok);
        const Vec3 k3 = unit_field(x + 0.5 * step * k2, ok);
        const Vec3 k4 = unit_field(x + step * k3, ok);
        if (!ok) break;
        x += (step / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      stalled[std::size_t(i)] = !ok || s == max_steps;
      Vec3 d = x - center;
      if (!(glm::length(d) > 0.0)) d = positions[std::size_t(i)] - center;
      directions[std::size_t(i)] = glm::normalize(d);
    });
  }
  if (interrupter != nullptr) interrupter->end();
  stats.stalled = std::size_t(std::count(stalled.begin(), stalled.end(), std::uint8_t{1}));
  stats.seconds_trace = seconds_since(t0);
  if (stats_out != nullptr) *stats_out = stats;
  return directions;
}

} // namespace levelset::spheremap
