#include "evolve2d/evolution2d.h"

#include "levelset/numerics/reinitialize.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace surfeltex::evolve2d {

using namespace levelset::numerics;

namespace {

/// Gathers the 7 values along one axis around (i, j), clamped at the grid border.
inline void line(const std::vector<double>& v, const Index2& d, int i, int j, int axis, double* out) {
  for (int k = -3; k <= 3; ++k) {
    const int a = axis == 0 ? std::clamp(i + k, 0, d.x - 1) : i;
    const int b = axis == 1 ? std::clamp(j + k, 0, d.y - 1) : j;
    out[k + 3] = v[std::size_t(b) * std::size_t(d.x) + std::size_t(a)];
  }
}

template <SpatialScheme S>
void derivatives(const std::vector<double>& v, const Index2& d, int i, int j, double inv_h, double& dmx, double& dpx,
                 double& dmy, double& dpy) {
  double l[7];
  line(v, d, i, j, 0, l);
  one_sided_derivatives<S>(l, inv_h, dmx, dpx);
  line(v, d, i, j, 1, l);
  one_sided_derivatives<S>(l, inv_h, dmy, dpy);
}

void derivatives(SpatialScheme s, const std::vector<double>& v, const Index2& d, int i, int j, double inv_h,
                 double& dmx, double& dpx, double& dmy, double& dpy) {
  switch (s) {
  case SpatialScheme::Upwind1: derivatives<SpatialScheme::Upwind1>(v, d, i, j, inv_h, dmx, dpx, dmy, dpy); break;
  case SpatialScheme::Eno2: derivatives<SpatialScheme::Eno2>(v, d, i, j, inv_h, dmx, dpx, dmy, dpy); break;
  case SpatialScheme::Eno3: derivatives<SpatialScheme::Eno3>(v, d, i, j, inv_h, dmx, dpx, dmy, dpy); break;
  case SpatialScheme::Weno5: derivatives<SpatialScheme::Weno5>(v, d, i, j, inv_h, dmx, dpx, dmy, dpy); break;
  }
}

/// Nodes with |phi| < bg, dilated by `grow` nodes (Chebyshev).
std::vector<std::size_t> band_nodes(const Grid2& phi, double bg, int grow) {
  const Index2 d = phi.geometry().dims;
  std::vector<char> mark(phi.values().size(), 0);
  for (int j = 0; j < d.y; ++j)
    for (int i = 0; i < d.x; ++i) {
      if (!(std::abs(phi.values()[phi.index(i, j)]) < bg)) continue;
      for (int b = std::max(0, j - grow); b <= std::min(d.y - 1, j + grow); ++b)
        for (int a = std::max(0, i - grow); a <= std::min(d.x - 1, i + grow); ++a) mark[phi.index(a, b)] = 1;
    }
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < mark.size(); ++k)
    if (mark[k]) out.push_back(k);
  return out;
}

int local_components(std::uint32_t members, bool eight, std::uint32_t must_touch) {
  std::uint32_t seen = 0;
  int count = 0;
  for (int s = 0; s < 9; ++s) {
    if (s == 4 || !(members & (1u << s)) || (seen & (1u << s))) continue;
    int stack[9], top = 0;
    stack[top++] = s;
    seen |= 1u << s;
    bool touches = must_touch == 0;
    while (top > 0) {
      const int k = stack[--top];
      if (must_touch & (1u << k)) touches = true;
      for (int m = 0; m < 9; ++m) {
        if (m == 4 || !(members & (1u << m)) || (seen & (1u << m))) continue;
        const int dx = std::abs(m % 3 - k % 3), dy = std::abs(m / 3 - k / 3);
        if (eight ? std::max(dx, dy) == 1 : dx + dy == 1) {
          seen |= 1u << m;
          stack[top++] = m;
        }
      }
    }
    if (touches) ++count;
  }
  return count;
}

} // namespace

bool is_simple_point_2d(std::uint32_t n) {
  const std::uint32_t ring = 0x1ffu & ~(1u << 4);
  const std::uint32_t four = (1u << 1) | (1u << 3) | (1u << 5) | (1u << 7);
  return local_components(n & ring, true, 0) == 1 && local_components(~n & ring, false, four) == 1;
}

void reinitialize(Grid2& phi, double half_width, int iterations, SpatialScheme scheme) {
  const GridGeometry2& g = phi.geometry();
  const double h = g.spacing, bg = half_width * h, dtau = 0.5 * h, inv_h = 1.0 / h;
  const Index2 d = g.dims;
  std::vector<double>& v = phi.values();
  const std::vector<double> phi0 = v;
  const std::vector<std::size_t> band = band_nodes(phi, bg, 2);
  std::vector<double> dist(band.size(), std::nan("")), sign(band.size());
  for (std::size_t n = 0; n < band.size(); ++n) {
    const int i = int(band[n] % std::size_t(d.x)), j = int(band[n] / std::size_t(d.x));
    const double p = phi0[band[n]];
    sign[n] = p < 0 ? -1.0 : 1.0;
    const double l = phi.clamped(i - 1, j), r = phi.clamped(i + 1, j), b = phi.clamped(i, j - 1), t = phi.clamped(i, j + 1);
    if (p == 0.0 || l * p < 0 || r * p < 0 || b * p < 0 || t * p < 0) {
      const double gx = 0.5 * (r - l), gy = 0.5 * (t - b);
      dist[n] = p * h / std::max(std::sqrt(gx * gx + gy * gy), 1e-6 * h);
    }
  }
  // TVD-RK3 in pseudo-time, as in 3D: forward Euler is unstable with WENO5 for this
  // Hamilton–Jacobi equation, and every call roughened a distance function further.
  auto euler_stage = [&](const std::vector<double>& in, const std::vector<double>& start, const RkStage& rk,
                         std::vector<double>& out) {
    for (std::size_t n = 0; n < band.size(); ++n) {
      const std::size_t k = band[n];
      const int i = int(k % std::size_t(d.x)), j = int(k / std::size_t(d.x));
      double stepped;
      if (!std::isnan(dist[n])) {
        stepped = in[k] - dtau * inv_h * (sign[n] * std::abs(in[k]) - dist[n]);
      } else {
        double dmx, dpx, dmy, dpy;
        derivatives(scheme, in, d, i, j, inv_h, dmx, dpx, dmy, dpy);
        const double g2 = godunov_axis_sqr(sign[n] > 0, dmx, dpx) + godunov_axis_sqr(sign[n] > 0, dmy, dpy);
        stepped = in[k] - dtau * sign[n] * (std::sqrt(g2) - 1.0);
      }
      out[k] = std::clamp(rk.alpha == 0.0 ? stepped : rk.alpha * start[k] + rk.beta * stepped, -bg, bg);
    }
  };
  std::vector<double> start = v, stage_a = v, stage_b = v;
  const int stages = stage_count(TimeScheme::TvdRk3);
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t k : band) start[k] = v[k];
    const std::vector<double>* in = &start;
    for (int s = 0; s < stages; ++s) {
      std::vector<double>& out = s == stages - 1 ? v : (s == 0 ? stage_a : stage_b);
      euler_stage(*in, start, rk_stage(TimeScheme::TvdRk3, s), out);
      in = &out;
    }
  }
  for (std::size_t k : band)
    if ((phi0[k] < 0) != (v[k] < 0)) v[k] = phi0[k] < 0 ? -1e-3 * h : 1e-3 * h;
}

Evolution2D::Evolution2D(Grid2& phi, Evolution2DOptions options) : phi_(&phi), options_(std::move(options)) {
  if (!(options_.cfl > 0.0) || options_.cfl > 1.0) throw std::invalid_argument("evolve2d: cfl must be in (0, 1]");
  if (options_.motion.curvature_coefficient < 0.0) throw std::invalid_argument("evolve2d: b must be >= 0");
  if (!(options_.half_width >= 2.0)) throw std::invalid_argument("evolve2d: band half-width must be >= 2");
  if (options_.reinit_every < 0 || options_.reinit_distance < 0.0)
    throw std::invalid_argument("evolve2d: reinit settings must be >= 0");
  const double bg = options_.half_width * phi.geometry().spacing;
  for (double& x : phi.values()) x = std::clamp(x, -bg, bg);
}

double Evolution2D::stable_dt() const {
  const GridGeometry2& g = phi_->geometry();
  const double h = g.spacing, bg = options_.half_width * h;
  const Motion2& m = options_.motion;
  double vmax = 0.0;
  if (m.velocity) {
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        if (!(std::abs(phi_->values()[phi_->index(i, j)]) < bg)) continue;
        const Vec2 v = m.velocity(g.node_to_world(Index2(i, j)), time_);
        vmax = std::max(vmax, std::abs(v.x) + std::abs(v.y));
      }
  }
  speed_ = vmax + std::abs(m.normal_speed);
  const double rate = speed_ / h + 2.0 * 2.0 * m.curvature_coefficient / (h * h);
  if (rate <= 0.0) {
    if (std::isfinite(options_.max_dt)) return options_.max_dt;
    throw std::logic_error("evolve2d: no motion term is set, so there is no time step");
  }
  return std::min(options_.cfl / rate, options_.max_dt);
}

void Evolution2D::substep(const std::vector<double>& in, double t, double dt, double alpha, double beta,
                          std::vector<double>& out) const {
  const GridGeometry2& g = phi_->geometry();
  const Index2 d = g.dims;
  const double h = g.spacing, inv_h = 1.0 / h, bg = options_.half_width * h;
  const Motion2& m = options_.motion;
  const SpatialScheme scheme = spatial_scheme(options_.accuracy);
  auto at = [&](int i, int j) {
    return in[std::size_t(std::clamp(j, 0, d.y - 1)) * std::size_t(d.x) + std::size_t(std::clamp(i, 0, d.x - 1))];
  };
  for (std::size_t k : band_) {
    const int i = int(k % std::size_t(d.x)), j = int(k / std::size_t(d.x));
    double rhs = 0.0;
    if (m.curvature_coefficient != 0.0) {
      const double c = at(i, j);
      const double px = (at(i + 1, j) - at(i - 1, j)) * 0.5 * inv_h, py = (at(i, j + 1) - at(i, j - 1)) * 0.5 * inv_h;
      const double pxx = (at(i + 1, j) - 2 * c + at(i - 1, j)) * inv_h * inv_h;
      const double pyy = (at(i, j + 1) - 2 * c + at(i, j - 1)) * inv_h * inv_h;
      const double pxy = (at(i + 1, j + 1) - at(i + 1, j - 1) - at(i - 1, j + 1) + at(i - 1, j - 1)) * 0.25 * inv_h * inv_h;
      rhs += m.curvature_coefficient * (pxx * py * py - 2 * px * py * pxy + pyy * px * px) / (px * px + py * py + 1e-24);
    }
    if (m.velocity || m.normal_speed != 0.0) {
      double dmx, dpx, dmy, dpy;
      derivatives(scheme, in, d, i, j, inv_h, dmx, dpx, dmy, dpy);
      if (m.normal_speed != 0.0) {
        const bool pos = m.normal_speed > 0;
        rhs -= m.normal_speed * std::sqrt(godunov_axis_sqr(pos, dmx, dpx) + godunov_axis_sqr(pos, dmy, dpy));
      }
      if (m.velocity) {
        const Vec2 v = m.velocity(g.node_to_world(Index2(i, j)), t);
        rhs -= v.x * upwind_select(v.x, dmx, dpx) + v.y * upwind_select(v.y, dmy, dpy);
      }
    }
    const double stepped = in[k] + dt * rhs;
    out[k] = std::clamp(alpha == 0.0 ? stepped : alpha * start_[k] + beta * stepped, -bg, bg);
  }
}

void Evolution2D::take_step(double dt) {
  check_interrupt(options_.interrupter);
  std::vector<double>& v = phi_->values();
  band_ = band_nodes(*phi_, options_.half_width * phi_->geometry().spacing, 1);
  start_ = v;
  const TimeScheme ts = time_scheme(options_.accuracy);
  const int stages = stage_count(ts);
  a_ = v;
  b_ = v;
  const std::vector<double>* in = &start_;
  for (int s = 0; s < stages; ++s) {
    const RkStage rk = rk_stage(ts, s);
    std::vector<double>& out = s == stages - 1 ? v : (s == 0 ? a_ : b_);
    substep(*in, time_ + rk.time_offset * dt, dt, rk.alpha, rk.beta, out);
    in = &out;
  }
  if (options_.preserve_topology) {
    const Index2 d = phi_->geometry().dims;
    const double eps = 1e-3 * phi_->geometry().spacing;
    std::vector<std::pair<std::size_t, double>> flips;
    for (std::size_t k : band_)
      if ((start_[k] < 0) != (v[k] < 0)) {
        flips.emplace_back(k, v[k]);
        v[k] = start_[k];
      }
    for (const auto& [k, target] : flips) {
      const int i = int(k % std::size_t(d.x)), j = int(k / std::size_t(d.x));
      std::uint32_t bits = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int a = i + dx, b = j + dy;
          const bool fg = a >= 0 && b >= 0 && a < d.x && b < d.y && v[phi_->index(a, b)] < 0;
          if (fg) bits |= 1u << ((dy + 1) * 3 + dx + 1);
        }
      if (is_simple_point_2d(bits)) {
        v[k] = target;
      } else {
        v[k] = start_[k] < 0 ? -eps : eps;
        ++rejections_;
      }
    }
  }
  ++steps_;
  time_ += dt;
  last_dt_ = dt;
  // The front moves at most |V|_1 + |a| + b max|kappa|, the curvature taken over the nodes
  // within a voxel of the front (clamped to 1/h, like the 3D kernel). Without the curvature
  // part, reinit_every = 0 never reinitialised a pure curvature flow.
  double front_speed = speed_;
  const double h = phi_->geometry().spacing;
  if (options_.reinit_distance > 0.0 && options_.motion.curvature_coefficient > 0.0) {
    double kmax = 0.0;
    const Index2 d = phi_->geometry().dims;
    const std::vector<double>& v = phi_->values();
    for (std::size_t k : band_) {
      if (!(std::abs(v[k]) < h)) continue;
      const int i = int(k % std::size_t(d.x)), j = int(k / std::size_t(d.x));
      if (i < 1 || j < 1 || i >= d.x - 1 || j >= d.y - 1) continue;
      kmax = std::max(kmax, std::min(std::abs(phi_->node_curvature(i, j)), 1.0 / h));
    }
    front_speed += options_.motion.curvature_coefficient * kmax;
  }
  moved_ += dt * front_speed / h;
  const bool by_count = options_.reinit_every > 0 && steps_ % options_.reinit_every == 0;
  if (by_count || (options_.reinit_distance > 0.0 && moved_ >= options_.reinit_distance)) {
    moved_ = 0.0;
    const int iterations = options_.reinit_iterations > 0 ? options_.reinit_iterations
                           : by_count                     ? periodic_reinit_iterations(options_.half_width)
                                                          : int(std::ceil(options_.half_width)) + 1;
    reinitialize(*phi_, options_.half_width, iterations);
    ++reinitializations_;
  }
}

double Evolution2D::step() {
  const double dt = stable_dt();
  take_step(dt);
  return dt;
}

std::int64_t Evolution2D::advance_to(double t) {
  std::int64_t n = 0;
  const double tol = 1e-12 * std::max(1.0, std::abs(t));
  while (time_ < t - tol) {
    take_step(std::min(stable_dt(), t - time_));
    ++n;
  }
  return n;
}

} // namespace surfeltex::evolve2d
