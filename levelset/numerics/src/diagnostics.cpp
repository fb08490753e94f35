#include "levelset/numerics/diagnostics.h"

#include "levelset/base/parallel.h"

#include "levelset/numerics/edge_root.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace levelset::numerics {

namespace {
Index3 node_of(const Index3& origin, int i) {
  return origin + Index3(i % kBlockSize, (i / kBlockSize) % kBlockSize, i / (kBlockSize * kBlockSize));
}
} // namespace

template <typename Real>
std::vector<Vec3> zero_crossings(const LevelSetT<Real>& phi) {
  const SparseGrid<Real>& grid = phi.grid();
  const GridGeometry& g = grid.geometry();
  const std::int64_t n = grid.block_count();
  std::vector<std::vector<Vec3>> parts(static_cast<std::size_t>(n));
  parallel_for(0, n, 4, [&](std::int64_t b) {
    const Real* v = grid.block_values(b);
    const Index3 o = grid.block_origin(b);
    auto& out = parts[std::size_t(b)];
    for (int i = 0; i < kBlockVoxels; ++i) {
      const Index3 node = node_of(o, i);
      if (!g.contains(node)) continue;
      const double a = v[i];
      for (int axis = 0; axis < 3; ++axis) {
        Index3 m = node;
        m[axis] += 1;
        if (!g.contains(m)) continue;
        const double c = grid.value(m);
        if ((a < 0.0) == (c < 0.0)) continue;
        Index3 lo = node, hi = m;
        lo[axis] -= 1;
        hi[axis] += 1;
        const double pm = grid.value(lo), pp = grid.value(hi), bg = grid.background();
        const double t = edge_root(pm, a, c, pp, std::abs(pm) < bg && std::abs(pp) < bg);
        Vec3 p = g.node_to_world(node);
        p[axis] += t * g.spacing;
        out.push_back(p);
      }
    }
  });
  std::vector<Vec3> all;
  for (auto& p : parts) all.insert(all.end(), p.begin(), p.end());
  return all;
}

RadiusStats radius_stats(const std::vector<Vec3>& points, const Vec3& center) {
  RadiusStats s;
  s.count = points.size();
  if (points.empty()) return s;
  s.min = std::numeric_limits<double>::infinity();
  s.max = 0.0;
  double sum = 0.0;
  for (const Vec3& p : points) {
    const double r = glm::length(p - center);
    sum += r;
    s.min = std::min(s.min, r);
    s.max = std::max(s.max, r);
  }
  s.mean = sum / double(points.size());
  double var = 0.0;
  for (const Vec3& p : points) {
    const double r = glm::length(p - center) - s.mean;
    var += r * r;
  }
  s.rms_deviation = std::sqrt(var / double(points.size()));
  return s;
}

template <typename Real>
double enclosed_volume(const LevelSetT<Real>& phi) {
  const SparseGrid<Real>& grid = phi.grid();
  const GridGeometry& g = grid.geometry();
  const double h = g.spacing, eps = 1.5 * h;
  const std::int64_t n = grid.block_count();
  std::vector<double> sums(std::size_t(n), 0.0);
  parallel_for(0, n, 4, [&](std::int64_t b) {
    const Real* v = grid.block_values(b);
    const Index3 o = grid.block_origin(b);
    double s = 0.0;
    for (int i = 0; i < kBlockVoxels; ++i) {
      if (!g.contains(node_of(o, i))) continue;
      const double x = -double(v[i]);
      if (x <= -eps) continue;
      s += x >= eps ? 1.0 : 0.5 * (1.0 + x / eps + std::sin(M_PI * x / eps) / M_PI);
    }
    sums[std::size_t(b)] = s;
  });
  double total = 0.0;
  for (double s : sums) total += s;
  const Index3 bd = grid.block_dims();
  for (int z = 0; z < bd.z; ++z)
    for (int y = 0; y < bd.y; ++y)
      for (int x = 0; x < bd.x; ++x) {
        const Index3 bc(x, y, z);
        if (grid.entry(bc) != SparseGrid<Real>::kInside) continue;
        const Index3 lo = bc * kBlockSize, hi = glm::min(lo + Index3(kBlockSize), g.dims);
        total += double(hi.x - lo.x) * double(hi.y - lo.y) * double(hi.z - lo.z);
      }
  return total * h * h * h;
}

template <typename Real>
GradientError gradient_error(const LevelSetT<Real>& phi, double within) {
  const SparseGrid<Real>& grid = phi.grid();
  const GridGeometry& g = grid.geometry();
  const double bg = grid.background(), inv2h = 0.5 / g.spacing;
  GradientError e;
  double sum = 0.0;
  for (std::int64_t b = 0; b < grid.block_count(); ++b) {
    const Real* v = grid.block_values(b);
    const Index3 o = grid.block_origin(b);
    for (int i = 0; i < kBlockVoxels; ++i) {
      const Index3 node = node_of(o, i);
      if (!g.contains(node) || !(std::abs(v[i]) < within)) continue;
      double nb[6];
      bool ok = true;
      for (int k = 0; k < 6; ++k) {
        Index3 m = node;
        m[k / 2] += (k % 2) ? 1 : -1;
        nb[k] = grid.value(m);
        if (!(std::abs(nb[k]) < bg) || !g.contains(m)) ok = false;
      }
      if (!ok) continue;
      const Vec3 grad((nb[1] - nb[0]) * inv2h, (nb[3] - nb[2]) * inv2h, (nb[5] - nb[4]) * inv2h);
      const double err = std::abs(glm::length(grad) - 1.0);
      e.max_error = std::max(e.max_error, err);
      sum += err;
      ++e.count;
    }
  }
  e.mean_error = e.count ? sum / double(e.count) : 0.0;
  return e;
}

template <typename Real>
void interface_curvature_range(const LevelSetT<Real>& phi, double& min_kappa, double& max_kappa) {
  const auto points = zero_crossings(phi);
  const auto s = phi.sampler();
  min_kappa = std::numeric_limits<double>::infinity();
  max_kappa = -std::numeric_limits<double>::infinity();
  for (const Vec3& p : points) {
    const double k = s.curvature(p);
    min_kappa = std::min(min_kappa, k);
    max_kappa = std::max(max_kappa, k);
  }
}

template <typename Real>
std::string check_level_set(const LevelSetT<Real>& phi) {
  const SparseGrid<Real>& grid = phi.grid();
  const Real bg = grid.background();
  if (grid.block_count() == 0) return "the level set has no allocated blocks";
  const auto& values = grid.values();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) return "non-finite value at storage index " + std::to_string(i);
    if (std::abs(values[i]) > bg) return "value beyond the band at storage index " + std::to_string(i);
  }
  for (std::int64_t b = 0; b < grid.block_count(); ++b) {
    const auto& nb = grid.neighbors(b);
    for (int d = 0; d < 27; ++d) {
      const std::int32_t e = nb[std::size_t(d)];
      if (e >= 0) continue;
      // every node of b facing an unallocated neighbour must not be of the opposite far-field sign
      const Real far = grid.background_of(e);
      const Real* v = grid.block_values(b);
      const Index3 dir(d % 3 - 1, (d / 3) % 3 - 1, d / 9 - 1);
      for (int i = 0; i < kBlockVoxels; ++i) {
        const Index3 l = node_of(Index3(0), i);
        bool facing = true;
        for (int a = 0; a < 3; ++a)
          if ((dir[a] < 0 && l[a] != 0) || (dir[a] > 0 && l[a] != kBlockSize - 1)) facing = false;
        if (facing && v[i] == -far)
          return "block " + std::to_string(b) + " touches a far-field block of the opposite sign";
      }
    }
  }
  if (zero_crossings(phi).empty()) return "no zero crossing: the level set has no interface";
  return {};
}

#define LEVELSET_DIAGNOSTICS_INSTANTIATE(R)                                                                 \
  template std::vector<Vec3> zero_crossings<R>(const LevelSetT<R>&);                                        \
  template double enclosed_volume<R>(const LevelSetT<R>&);                                                  \
  template GradientError gradient_error<R>(const LevelSetT<R>&, double);                                    \
  template void interface_curvature_range<R>(const LevelSetT<R>&, double&, double&);                        \
  template std::string check_level_set<R>(const LevelSetT<R>&);
LEVELSET_DIAGNOSTICS_INSTANTIATE(float)
LEVELSET_DIAGNOSTICS_INSTANTIATE(double)
#undef LEVELSET_DIAGNOSTICS_INSTANTIATE

} // namespace levelset::numerics
