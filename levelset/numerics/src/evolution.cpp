#include "levelset/numerics/evolution.h"
#include "levelset/base/error.h"

#include "curvature_extension.h"
#include "stage_output.h"
#include "levelset/base/parallel.h"
#include "levelset/numerics/reinitialize.h"
#include "levelset/numerics/stencils.h"
#include "levelset/numerics/topology.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace levelset::numerics {

const char* to_string(Accuracy a) {
  switch (a) {
  case Accuracy::Low: return "low";
  case Accuracy::Medium: return "medium";
  case Accuracy::High: return "high";
  case Accuracy::VeryHigh: return "very-high";
  }
  return "?";
}

Accuracy accuracy_from_string(std::string_view s) {
  if (s == "low") return Accuracy::Low;
  if (s == "medium") return Accuracy::Medium;
  if (s == "high") return Accuracy::High;
  if (s == "very-high" || s == "very_high" || s == "veryhigh") return Accuracy::VeryHigh;
  throw usage_error("unknown accuracy '" + std::string(s) + "' (low, medium, high, very-high)");
}

const char* display_name(Accuracy a) {
  switch (a) {
  case Accuracy::Low: return "Low (Euler + first-order upwind)";
  case Accuracy::Medium: return "Medium (Euler + ENO2)";
  case Accuracy::High: return "High (TVD-RK2 + ENO3)";
  case Accuracy::VeryHigh: return "Very high (TVD-RK3 + WENO5)";
  }
  return "?";
}

const char* to_string(CurvatureSpeed s) {
  switch (s) {
  case CurvatureSpeed::Auto: return "auto";
  case CurvatureSpeed::Node: return "node";
  case CurvatureSpeed::Extension: return "extension";
  }
  return "?";
}

CurvatureSpeed curvature_speed_from_string(std::string_view s) {
  if (s == "auto") return CurvatureSpeed::Auto;
  if (s == "node") return CurvatureSpeed::Node;
  if (s == "extension") return CurvatureSpeed::Extension;
  throw usage_error("unknown curvature speed '" + std::string(s) + "' (auto, node, extension)");
}

TimeScheme time_scheme(Accuracy a) {
  switch (a) {
  case Accuracy::Low:
  case Accuracy::Medium: return TimeScheme::Euler;
  case Accuracy::High: return TimeScheme::TvdRk2;
  case Accuracy::VeryHigh: return TimeScheme::TvdRk3;
  }
  throw usage_error("bad accuracy");
}

SpatialScheme spatial_scheme(Accuracy a) {
  switch (a) {
  case Accuracy::Low: return SpatialScheme::Upwind1;
  case Accuracy::Medium: return SpatialScheme::Eno2;
  case Accuracy::High: return SpatialScheme::Eno3;
  case Accuracy::VeryHigh: return SpatialScheme::Weno5;
  }
  throw usage_error("bad accuracy");
}

namespace {

/// Effective constant normal speed: a, plus b * mean kappa for volume-preserving flow
/// (F = a - b (kappa - kappa_mean) = (a + b kappa_mean) - b kappa).
double effective_normal_speed(const Motion& m) {
  return m.normal_speed + (m.volume_preserving ? m.curvature_coefficient * m.mean_curvature : 0.0);
}

/// Parameters of one substep, in the value type.
template <typename Real>
struct SubstepParams {
  Real dt, alpha, beta, inv_h, a, b, bg;
  double t;
  Real h, snap;
};

/// The per-block kernel. Conv/Normal/Curv switch the three terms at compile time;
/// Combine says whether the stage combines with phi^n (alpha != 0). The loop over a row of
/// the block has no branch, so it vectorises: far-field nodes (the node and its 6
/// neighbours clamped: grad phi = 0, nothing moves) are computed like the others and
/// selected at the end.
template <typename Real, SpatialScheme S, bool Conv, bool Normal, bool Curv, bool Combine>
void substep_block(const SparseGrid<Real>& grid, const Motion& motion, const SubstepParams<Real>& p,
                   const Real* in, const Real* phi0, Real* out, std::int64_t b, SubstepReport* report,
                   BlockBandStats* band) {
  alignas(64) Real tile[kTileVoxels];
  // The curvature term reads +-1 node, the thin-band check +-2, the one-sided schemes +-3.
  if constexpr (Conv || Normal) gather_tile<kHalo>(grid, in, b, tile);
  else gather_tile<2>(grid, in, b, tile);
  const Real* p0 = phi0 + b * kBlockVoxels;
  Real* o = out + b * kBlockVoxels;
  const Index3 origin = grid.block_origin(b);
  const GridGeometry& g = grid.geometry();
  constexpr std::ptrdiff_t sx = 1, sy = kTileStrideY, sz = kTileStrideZ;
  const Real half_inv_h = Real(0.5) * p.inv_h, inv_h2 = p.inv_h * p.inv_h, quarter_inv_h2 = Real(0.25) * inv_h2;
  const Real tiny = Real(1e-12);
  const bool positive_speed = p.a > Real(0);
  const Real half_h = Real(0.5) * p.h, bg = p.bg;
  Real front_kappa2 = Real(0), gradient_error = Real(0);
  bool thin = false;
  for (int z = 0; z < kBlockSize; ++z)
    for (int y = 0; y < kBlockSize; ++y) {
      const Real* row = tile + tile_index(0, y, z);
      const int base = local_index(0, y, z);
      if (row_is_far_field(row, bg)) {
        // nothing moves here: only the RK combination applies (most rows of a block beside the band)
        for (int x = 0; x < kBlockSize; ++x)
          o[base + x] = Combine ? std::clamp(p.alpha * p0[base + x] + p.beta * row[x], -bg, bg) : row[x];
        continue;
      }
      Real row_kappa2[kBlockSize], row_thin[kBlockSize], row_drift[kBlockSize];
#pragma GCC unroll 1
      for (int x = 0; x < kBlockSize; ++x) {
        const Real* c = row + x;
        const Real c0 = c[0];
        const Real nearest_of_six = std::min(std::min(std::min(std::abs(c[sx]), std::abs(c[-sx])),
                                                      std::min(std::abs(c[sy]), std::abs(c[-sy]))),
                                             std::min(std::abs(c[sz]), std::abs(c[-sz])));
        const bool far = std::min(std::abs(c0), nearest_of_six) >= bg;
        Real rhs = Real(0), kappa2 = Real(0);
        const Real gx = (c[sx] - c[-sx]) * half_inv_h, gy = (c[sy] - c[-sy]) * half_inv_h,
                   gz = (c[sz] - c[-sz]) * half_inv_h;
        // Drift from a distance function at the nodes next to the front (those the front's
        // stencils read), where no difference reads the clamp: | |grad phi|^2 - 1 | with the
        // first-order Godunov gradient, which is 1 across the kinks of a distance function (a
        // thin part's axis), where a central one is not.
        const Real farthest_of_six = std::max(std::max(std::max(std::abs(c[sx]), std::abs(c[-sx])),
                                                       std::max(std::abs(c[sy]), std::abs(c[-sy]))),
                                              std::max(std::abs(c[sz]), std::abs(c[-sz])));
        const bool outside = c0 > Real(0);
        const Real upwind2 = godunov_axis_sqr(outside, (c0 - c[-sx]) * p.inv_h, (c[sx] - c0) * p.inv_h) +
                             godunov_axis_sqr(outside, (c0 - c[-sy]) * p.inv_h, (c[sy] - c0) * p.inv_h) +
                             godunov_axis_sqr(outside, (c0 - c[-sz]) * p.inv_h, (c[sz] - c0) * p.inv_h);
        row_drift[x] = std::abs(c0) < p.h && farthest_of_six < bg ? std::abs(upwind2 - Real(1)) : Real(0);
        if constexpr (Curv) {
          const Real px = gx, py = gy, pz = gz;
          const Real c2 = Real(2) * c0;
          const Real pxx = (c[sx] - c2 + c[-sx]) * inv_h2, pyy = (c[sy] - c2 + c[-sy]) * inv_h2,
                     pzz = (c[sz] - c2 + c[-sz]) * inv_h2;
          const Real pxy = (c[sx + sy] - c[sx - sy] - c[-sx + sy] + c[-sx - sy]) * quarter_inv_h2;
          const Real pxz = (c[sx + sz] - c[sx - sz] - c[-sx + sz] + c[-sx - sz]) * quarter_inv_h2;
          const Real pyz = (c[sy + sz] - c[sy - sz] - c[-sy + sz] + c[-sy - sz]) * quarter_inv_h2;
          const Real kg = curvature_times_gradient(px, py, pz, pxx, pyy, pzz, pxy, pxz, pyz, tiny);
          rhs += p.b * kg;
          // kappa^2 = (kappa |grad phi|)^2 / |grad phi|^2 (no square root in the loop: it
          // would keep the loop from vectorising)
          kappa2 = std::min(kg * kg / (px * px + py * py + pz * pz + tiny), inv_h2);
        }
        // the curvature of the nodes next to the front bounds its speed (reinitialisation trigger)
        row_kappa2[x] = !far && std::abs(c0) < p.h ? kappa2 : Real(0);
        const Real farthest_two_away = std::max(std::max(std::max(std::abs(c[2 * sx]), std::abs(c[-2 * sx])),
                                                         std::max(std::abs(c[2 * sy]), std::abs(c[-2 * sy]))),
                                                std::max(std::abs(c[2 * sz]), std::abs(c[-2 * sz])));
        row_thin[x] = !far && std::abs(c0) < half_h && farthest_two_away >= bg ? Real(1) : Real(0);
        if constexpr (Conv || Normal) {
          Real v[7], dmx, dpx, dmy, dpy, dmz, dpz;
          for (int k = 0; k < 7; ++k) v[k] = c[(k - 3) * sx];
          one_sided_derivatives<S>(v, p.inv_h, dmx, dpx);
          for (int k = 0; k < 7; ++k) v[k] = c[(k - 3) * sy];
          one_sided_derivatives<S>(v, p.inv_h, dmy, dpy);
          for (int k = 0; k < 7; ++k) v[k] = c[(k - 3) * sz];
          one_sided_derivatives<S>(v, p.inv_h, dmz, dpz);
          if constexpr (Normal) {
            const Real g2 = godunov_axis_sqr(positive_speed, dmx, dpx) + godunov_axis_sqr(positive_speed, dmy, dpy) +
                            godunov_axis_sqr(positive_speed, dmz, dpz);
            rhs -= p.a * std::sqrt(g2);
          }
          if constexpr (Conv) {
            if (!far) {
              const Vec3 vel = motion.velocity(g.node_to_world(origin + Index3(x, y, z)), p.t);
              const Real u = Real(vel.x), w = Real(vel.y), s = Real(vel.z);
              rhs -= u * upwind_select(u, dmx, dpx) + w * upwind_select(w, dmy, dpy) + s * upwind_select(s, dmz, dpz);
            }
          }
        }
        const Real stepped = c0 + p.dt * rhs;
        Real combined = stepped, far_value = c0;
        if constexpr (Combine) {
          combined = p.alpha * p0[base + x] + p.beta * stepped;
          far_value = std::clamp(p.alpha * p0[base + x] + p.beta * c0, -bg, bg);
        }
        // Values within snap of the band edge count as far field: otherwise the curvature
        // term, which is not zero across the clamp's kink, would creep the band outwards by
        // a node per step with ever tinier departures from +-bg. Only the last RK stage
        // snaps: a snap in an intermediate stage is a perturbation the stage combination
        // does not cancel (it made RK2 / RK3 less accurate than Euler, docs/numerics.md).
        const Real clamped = std::clamp(combined, -bg, bg);
        const Real snapped = std::abs(clamped) > bg - p.snap ? std::copysign(bg, clamped) : clamped;
        o[base + x] = far ? far_value : snapped;
      }
      for (int x = 0; x < kBlockSize; ++x) {
        front_kappa2 = std::max(front_kappa2, row_kappa2[x]);
        thin = thin || row_thin[x] > Real(0);
        gradient_error = std::max(gradient_error, row_drift[x]);
      }
    }
  detail::finish_stage_block(grid, b, p0, o, report, band);
  if (report != nullptr) {
    report[b].front_curvature = std::sqrt(double(front_kappa2));
    report[b].thin = thin;
    report[b].gradient_error = double(gradient_error);
  }
}

template <typename Real, SpatialScheme S, bool Conv, bool Normal, bool Curv>
void run_substep(const SparseGrid<Real>& grid, const Motion& motion, const SubstepParams<Real>& p, const Real* in,
                 const Real* phi0, Real* out, SubstepReport* report, BlockBandStats* band) {
  if (p.alpha == Real(0))
    parallel_for(0, grid.block_count(), 16, [&](std::int64_t b) {
      substep_block<Real, S, Conv, Normal, Curv, false>(grid, motion, p, in, phi0, out, b, report, band);
    });
  else
    parallel_for(0, grid.block_count(), 16, [&](std::int64_t b) {
      substep_block<Real, S, Conv, Normal, Curv, true>(grid, motion, p, in, phi0, out, b, report, band);
    });
}

template <typename Real, SpatialScheme S>
void dispatch_terms(const SparseGrid<Real>& grid, const Motion& motion, const SubstepParams<Real>& p, const Real* in,
                    const Real* phi0, Real* out, SubstepReport* r, BlockBandStats* band) {
  const bool conv = motion.has_convection(), normal = p.a != Real(0), curv = p.b != Real(0);
  const int key = (conv ? 4 : 0) | (normal ? 2 : 0) | (curv ? 1 : 0);
  switch (key) {
  case 0: run_substep<Real, S, false, false, false>(grid, motion, p, in, phi0, out, r, band); break;
  case 1: run_substep<Real, S, false, false, true>(grid, motion, p, in, phi0, out, r, band); break;
  case 2: run_substep<Real, S, false, true, false>(grid, motion, p, in, phi0, out, r, band); break;
  case 3: run_substep<Real, S, false, true, true>(grid, motion, p, in, phi0, out, r, band); break;
  case 4: run_substep<Real, S, true, false, false>(grid, motion, p, in, phi0, out, r, band); break;
  case 5: run_substep<Real, S, true, false, true>(grid, motion, p, in, phi0, out, r, band); break;
  case 6: run_substep<Real, S, true, true, false>(grid, motion, p, in, phi0, out, r, band); break;
  default: run_substep<Real, S, true, true, true>(grid, motion, p, in, phi0, out, r, band); break;
  }
}

} // namespace

template <typename Real>
void euler_substep(const SparseGrid<Real>& grid, const Motion& motion, SpatialScheme scheme, double t, double dt,
                   const Real* in, const Real* phi0, double alpha, double beta, Real* out) {
  euler_substep<Real>(grid, motion, scheme, t, dt, in, phi0, alpha, beta, out, nullptr, true, nullptr);
}

template <typename Real>
void euler_substep(const SparseGrid<Real>& grid, const Motion& motion, SpatialScheme scheme, double t, double dt,
                   const Real* in, const Real* phi0, double alpha, double beta, Real* out, SubstepReport* r,
                   bool last_stage, BlockBandStats* band) {
  SubstepParams<Real> p{Real(dt),
                        Real(alpha),
                        Real(beta),
                        Real(1.0 / grid.geometry().spacing),
                        Real(effective_normal_speed(motion)),
                        Real(motion.curvature_coefficient),
                        grid.background(),
                        t,
                        Real(grid.geometry().spacing),
                        Real(last_stage ? 1e-2 * grid.geometry().spacing : 0.0)};
  if (motion.curvature_coefficient < 0.0)
    throw usage_error("evolution: curvature coefficient b must be >= 0 (backward heat flow is ill-posed)");
  if (alpha == 0.0) phi0 = in; // not read
  const bool hyperbolic = motion.has_convection() || p.a != Real(0);
  if (!hyperbolic) scheme = SpatialScheme::Upwind1; // curvature only: the scheme is irrelevant
  switch (scheme) {
  case SpatialScheme::Upwind1: dispatch_terms<Real, SpatialScheme::Upwind1>(grid, motion, p, in, phi0, out, r, band); break;
  case SpatialScheme::Eno2: dispatch_terms<Real, SpatialScheme::Eno2>(grid, motion, p, in, phi0, out, r, band); break;
  case SpatialScheme::Eno3: dispatch_terms<Real, SpatialScheme::Eno3>(grid, motion, p, in, phi0, out, r, band); break;
  case SpatialScheme::Weno5: dispatch_terms<Real, SpatialScheme::Weno5>(grid, motion, p, in, phi0, out, r, band); break;
  }
}

// ---------------------------------------------------------------------------------------
// EvolutionT

template <typename Real>
EvolutionT<Real>::EvolutionT(LevelSetT<Real>& level_set, EvolutionOptions options)
    : ls_(&level_set), options_(std::move(options)) {
  if (!(options_.cfl > 0.0) || options_.cfl > 1.0) throw usage_error("evolution: cfl must be in (0, 1]");
  if (options_.reinit_every < 0) throw usage_error("evolution: reinit_every must be >= 0");
  if (!(options_.reinit_gradient_tolerance >= 0.0) || options_.reinit_gradient_interval < 0)
    throw usage_error("evolution: reinit_gradient_tolerance and reinit_gradient_interval must be >= 0");
  if (options_.motion.curvature_coefficient < 0.0)
    throw usage_error("evolution: curvature coefficient b must be >= 0");
  if (options_.reinit_distance < 0.0) throw usage_error("evolution: reinit_distance must be >= 0");
  if (!(options_.max_dt > 0.0)) throw usage_error("evolution: max_dt must be positive");
  const Motion& m = options_.motion;
  const bool curvature_only =
      !m.has_convection() && m.normal_speed == 0.0 && !m.volume_preserving && m.curvature_coefficient > 0.0;
  // Not under topology preservation: where the constraint holds a thin part, phi is no
  // distance and the tracked surfels there do not converge onto the extension's front
  // (docs/numerics.md).
  if (options_.curvature_speed == CurvatureSpeed::Auto)
    options_.curvature_speed =
        curvature_only && !options_.preserve_topology && ls_->half_width() >= detail::kExtensionAutoHalfWidth
            ? CurvatureSpeed::Extension
            : CurvatureSpeed::Node;
  if (options_.curvature_speed == CurvatureSpeed::Extension) {
    if (!curvature_only)
      throw usage_error("evolution: the extension curvature speed needs curvature as the only motion term");
    if (ls_->half_width() < kExtensionMinHalfWidth)
      throw usage_error("evolution: the extension curvature speed needs a band half-width >= 4 voxels");
  }
  if (options_.threads > 0) set_thread_count(options_.threads);
  stats_.active_voxels = ls_->active_voxel_count();
  stats_.blocks = ls_->block_count();
  update_mean_curvature();
}

template <typename Real>
void EvolutionT<Real>::update_mean_curvature() {
  if (!options_.motion.volume_preserving) return;
  const SparseGrid<Real>& grid = ls_->grid();
  const double h = grid.geometry().spacing, eps = 1.5 * h;
  const std::int64_t n = grid.block_count();
  std::vector<double> num(std::size_t(n), 0.0), den(std::size_t(n), 0.0);
  const auto sampler = ls_->sampler();
  parallel_for(0, n, 4, [&](std::int64_t b) {
    const Real* v = grid.block_values(b);
    const Index3 o = grid.block_origin(b);
    double sn = 0.0, sd = 0.0;
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x) {
          const double phi = v[local_index(x, y, z)];
          if (std::abs(phi) >= eps || !grid.geometry().contains(o + Index3(x, y, z))) continue;
          const double delta = (1.0 + std::cos(M_PI * phi / eps)) / (2.0 * eps);
          sn += delta * sampler.node_curvature(o + Index3(x, y, z));
          sd += delta;
        }
    num[std::size_t(b)] = sn;
    den[std::size_t(b)] = sd;
  });
  double sn = 0.0, sd = 0.0;
  for (std::int64_t b = 0; b < n; ++b) {
    sn += num[std::size_t(b)];
    sd += den[std::size_t(b)];
  }
  options_.motion.mean_curvature = sd > 0.0 ? sn / sd : 0.0;
}

template <typename Real>
double EvolutionT<Real>::stable_dt() const {
  const SparseGrid<Real>& grid = ls_->grid();
  const double h = grid.geometry().spacing;
  const Motion& m = options_.motion;
  double rate = 0.0;
  if (m.has_convection()) {
    const std::int64_t n = grid.block_count();
    std::vector<double> vmax(std::size_t(n), 0.0);
    const Real bg = grid.background();
    parallel_for(0, n, 16, [&](std::int64_t b) {
      const Real* v = grid.block_values(b);
      const Index3 o = grid.block_origin(b);
      double mx = 0.0;
      for (int z = 0; z < kBlockSize; ++z)
        for (int y = 0; y < kBlockSize; ++y)
          for (int x = 0; x < kBlockSize; ++x) {
            if (!(std::abs(v[local_index(x, y, z)]) < bg)) continue;
            const Vec3 vel = m.velocity(grid.geometry().node_to_world(o + Index3(x, y, z)), stats_.time);
            mx = std::max(mx, std::abs(vel.x) + std::abs(vel.y) + std::abs(vel.z));
          }
      vmax[std::size_t(b)] = mx;
    });
    double mx = 0.0;
    for (double v : vmax) mx = std::max(mx, v);
    rate += mx / h;
  }
  rate += std::abs(effective_normal_speed(m)) / h;
  hyperbolic_speed_ = rate * h;
  rate += 2.0 * 3.0 * m.curvature_coefficient / (h * h);
  if (rate <= 0.0) {
    if (std::isfinite(options_.max_dt)) return options_.max_dt;
    throw internal_error("evolution: no motion term is set, so there is no time step");
  }
  return std::min(options_.cfl / rate, options_.max_dt);
}

template <typename Real>
double EvolutionT<Real>::take_step(double dt, StepObserver* observer) {
  check_interrupt(options_.interrupter);
  SparseGrid<Real>& grid = ls_->grid();
  const TimeScheme ts = time_scheme(options_.accuracy);
  const SpatialScheme ss = spatial_scheme(options_.accuracy);
  const int stages = stage_count(ts);
  std::vector<Real>& values = grid.values();
  // Buffers: phi^n stays in `values` while the stages run; the last stage writes next_,
  // which then becomes the values, and next_ holds phi^n (the topology constraint reads it).
  next_.resize(values.size());
  if (stages > 1) stage_a_.resize(values.size());
  if (stages > 2) stage_b_.resize(values.size());
  const std::size_t nblocks = std::size_t(grid.block_count());
  const Real* start = values.data();
  const Real* in = start;
  reports_.assign(nblocks, SubstepReport{});
  stage_reports_.resize(nblocks);
  band_stats_.resize(nblocks);
  for (int s = 0; s < stages; ++s) {
    const RkStage rk = rk_stage(ts, s);
    const double t_stage = stats_.time + rk.time_offset * dt;
    const bool last = s == stages - 1;
    if (observer != nullptr) {
      // Stage 0 reads phi^n, whose fields the previous step's end (or sampler()) may hold.
      if (s > 0 || !fields_valid_) compute_node_fields(grid, in, fields_);
      fields_valid_ = false; // the values are about to change
      const LevelSetSampler<Real> field(grid, in, &options_.motion, t_stage, &fields_);
      observer->on_stage(field, dt, s, stages);
    }
    Real* out = last ? next_.data() : (s == 0 ? stage_a_.data() : stage_b_.data());
    BlockBandStats* band = last ? band_stats_.data() : nullptr;
    if (options_.curvature_speed == CurvatureSpeed::Extension)
      detail::curvature_extension_substep(grid, options_.motion.curvature_coefficient, dt, in, start, rk.alpha,
                                          rk.beta, out, front_curvature_, stage_reports_.data(), last, band);
    else
      euler_substep(grid, options_.motion, ss, t_stage, dt, in, start, rk.alpha, rk.beta, out, stage_reports_.data(),
                    last, band);
    fields_valid_ = false;
    for (std::size_t b = 0; b < nblocks; ++b) {
      reports_[b].front_curvature = std::max(reports_[b].front_curvature, stage_reports_[b].front_curvature);
      reports_[b].thin = reports_[b].thin || stage_reports_[b].thin;
      if (s == 0) reports_[b].gradient_error = stage_reports_[b].gradient_error; // of phi^n
      if (last) reports_[b].sign_changed = stage_reports_[b].sign_changed;
    }
    in = out;
  }
  values.swap(next_);
  const std::vector<Real>& previous = next_; // phi^n
  changed_blocks_.clear();
  for (std::size_t b = 0; b < nblocks; ++b)
    if (reports_[b].sign_changed) changed_blocks_.push_back(std::int64_t(b));
  if (options_.preserve_topology) {
    const Real eps = Real(1e-3 * grid.geometry().spacing);
    refused_.clear();
    // Refused nodes keep their old sign at +-eps: inside the band, so the band statistics
    // of the kernel stay valid.
    stats_.topology_rejections +=
        preserve_topology(grid, previous.data(), values.data(), eps, &refused_, &changed_blocks_);
  }
  stats_.steps += 1;
  stats_.time += dt;
  stats_.last_dt = dt;
  const bool periodic = options_.reinit_every > 0 && stats_.steps % options_.reinit_every == 0;
  const std::int64_t band_changes_before = stats_.band_changes;
  if (reinitialize_on_demand(dt, periodic)) {
    stats_.band_changes += ls_->update_band();
    stats_.active_voxels = ls_->active_voxel_count();
  } else {
    // Band upkeep adds far-field blocks and frees blocks without band nodes: the count of
    // band nodes is the kernel's.
    std::int64_t active = 0;
    for (const BlockBandStats& st : band_stats_) active += st.active;
    stats_.band_changes += ls_->update_band(band_stats_);
    stats_.active_voxels = active;
  }
  if (stats_.band_changes != band_changes_before && !block_clock_.empty()) {
    // a block position allocated anew starts counting from zero
    const std::vector<std::int32_t>& table = grid.table();
    for (std::size_t t = 0; t < table.size(); ++t)
      if (table[t] < 0) block_clock_[t] = BlockClock{};
  }
  stats_.blocks = ls_->block_count();
  check_band_inside();
  update_mean_curvature();
  if (observer != nullptr) observer->on_step_end(sampler(), stats_.time, int(stats_.steps));
  return dt;
}

template <typename Real>
void EvolutionT<Real>::check_band_inside() const {
  // Beyond the grid phi reads +background. Once the front (a node with |phi| < h) is within
  // the stencils' reach (kHalo nodes) of the outer layer, the front's own update reads that
  // far field where phi is still a distance: stop rather than go on with a wrong front.
  const SparseGrid<Real>& grid = ls_->grid();
  const GridGeometry& g = grid.geometry();
  const Index3 dims = g.dims;
  const int reach = kHalo;
  const Real h = Real(g.spacing);
  for (std::int64_t b = 0; b < grid.block_count(); ++b) {
    const Index3 o = grid.block_origin(b);
    if (o.x >= reach && o.y >= reach && o.z >= reach && o.x + kBlockSize + reach <= dims.x &&
        o.y + kBlockSize + reach <= dims.y && o.z + kBlockSize + reach <= dims.z)
      continue; // no node of the block within the band's width of the boundary
    const Real* v = grid.block_values(b);
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x) {
          const Index3 n = o + Index3(x, y, z);
          const Index3 from_far_side = dims - Index3(1) - n;
          const int to_boundary = std::min({n.x, n.y, n.z, from_far_side.x, from_far_side.y, from_far_side.z});
          if (to_boundary >= reach || !g.contains(n) || !(std::abs(v[local_index(x, y, z)]) < h)) continue;
          const Vec3 p = g.node_to_world(n);
          throw FrontAtBoundary("evolution: the front came within " + std::to_string(reach) +
                                " voxels of the grid's boundary at step " + std::to_string(stats_.steps) +
                                " (t = " + std::to_string(stats_.time) + ") near (" + std::to_string(p.x) + ", " +
                                std::to_string(p.y) + ", " + std::to_string(p.z) +
                                "): the grid does not hold the motion's reach");
        }
  }
}

template <typename Real>
bool EvolutionT<Real>::reinitialize_on_demand(double dt, bool periodic) {
  const SparseGrid<Real>& grid = ls_->grid();
  const double h = grid.geometry().spacing, b_coef = options_.motion.curvature_coefficient;
  const std::size_t nblocks = reports_.size();
  const double tolerance = options_.reinit_gradient_tolerance;
  // One on demand repairs a drifted band, so it sweeps the whole band (measured: 4
  // iterations there left a 1e-5 R radius error per call on the h = 1/64 sphere, 8 about
  // 3e-6, docs/numerics.md); a periodic one finds a band still nearly a distance.
  const int sweep = options_.reinit_iterations > 0 ? options_.reinit_iterations
                    : periodic                      ? periodic_reinit_iterations(ls_->half_width())
                                                    : int(std::ceil(2.0 * ls_->half_width())) + 2;
  ReinitOptions ro;
  ro.iterations = sweep;
  const auto run = [&](const std::vector<std::int64_t>* blocks, bool thin) {
    ro.blocks = blocks;
    reinitialize(*ls_, ro);
    stats_.reinitializations += 1;
    stats_.reinitialized_blocks += blocks != nullptr ? std::int64_t(blocks->size()) : std::int64_t(nblocks);
    if (thin) stats_.thin_band_reinitializations += 1;
    return true;
  };
  double front_curvature = 0.0, drift = 0.0;
  bool thin = false;
  for (const SubstepReport& r : reports_) {
    front_curvature = std::max(front_curvature, r.front_curvature);
    drift = std::max(drift, r.gradient_error);
    thin = thin || r.thin;
  }
  thin = thin && options_.reinit_when_thin;
  const bool drifted = tolerance > 0.0 && drift > tolerance;
  // The front moves at most |V|_1 + |a_eff| + b max|kappa| (kappa over the nodes next to it).
  moved_since_reinit_ += dt * (hyperbolic_speed_ + b_coef * front_curvature) / h;
  const bool moved = options_.reinit_distance > 0.0 && moved_since_reinit_ >= options_.reinit_distance;
  if (periodic || !options_.reinit_local) {
    if (!(periodic || moved || thin || drifted)) return false;
    moved_since_reinit_ = 0.0;
    block_clock_.assign(grid.table().size(), BlockClock{});
    return run(nullptr, thin && !periodic && !moved);
  }
  // Local: per block position, the distance its front may have moved (the curvature of the
  // front in the block and its neighbours: the front may enter from there).
  if (block_clock_.empty()) // nothing was reinitialised yet: the drift trigger may fire at once
    block_clock_.assign(grid.table().size(), BlockClock{0.0f, options_.reinit_gradient_interval});
  std::vector<char> asks(nblocks, 0);
  bool any = false, any_thin = false;
  for (std::size_t b = 0; b < nblocks; ++b) {
    double kappa = reports_[b].front_curvature;
    for (const std::int32_t e : grid.neighbors(std::int64_t(b)))
      if (e >= 0) kappa = std::max(kappa, reports_[std::size_t(e)].front_curvature);
    BlockClock& clock = block_clock_[grid.table_index(grid.block_coord(std::int64_t(b)))];
    clock.moved += float(dt * (hyperbolic_speed_ + b_coef * kappa) / h);
    clock.steps += 1;
    const bool block_thin = options_.reinit_when_thin && reports_[b].thin;
    const bool block_drifted = tolerance > 0.0 && reports_[b].gradient_error > tolerance &&
                               clock.steps >= options_.reinit_gradient_interval;
    asks[b] = (options_.reinit_distance > 0.0 && clock.moved >= options_.reinit_distance) || block_thin ||
              block_drifted;
    any = any || asks[b];
    any_thin = any_thin || block_thin;
  }
  if (!any) return false;
  // The blocks that ask, their neighbours, and the blocks more than halfway to asking by
  // distance (so that a front moving alike everywhere is reinitialised in one call, not block
  // by block over the following steps); in slot order.
  std::vector<char> covered(nblocks, 0);
  for (std::size_t b = 0; b < nblocks; ++b) {
    const BlockClock& clock = block_clock_[grid.table_index(grid.block_coord(std::int64_t(b)))];
    if (options_.reinit_distance > 0.0 && clock.moved >= 0.5 * options_.reinit_distance) covered[b] = 1;
    if (asks[b])
      for (const std::int32_t e : grid.neighbors(std::int64_t(b)))
        if (e >= 0) covered[std::size_t(e)] = 1;
  }
  reinit_blocks_.clear();
  for (std::size_t b = 0; b < nblocks; ++b)
    if (covered[b]) {
      reinit_blocks_.push_back(std::int64_t(b));
      block_clock_[grid.table_index(grid.block_coord(std::int64_t(b)))] = BlockClock{};
    }
  moved_since_reinit_ = 0.0;
  return run(&reinit_blocks_, any_thin);
}

template <typename Real>
LevelSetSampler<Real> EvolutionT<Real>::sampler() const {
  const SparseGrid<Real>& grid = ls_->grid();
  if (!fields_valid_) {
    compute_node_fields(grid, grid.values().data(), fields_);
    fields_valid_ = true;
  }
  return LevelSetSampler<Real>(grid, grid.values().data(), &options_.motion, stats_.time, &fields_);
}

template <typename Real>
double EvolutionT<Real>::step(StepObserver* observer) {
  return take_step(stable_dt(), observer);
}

template <typename Real>
std::int64_t EvolutionT<Real>::advance_to(double t, StepObserver* observer) {
  std::int64_t n = 0;
  const double tol = 1e-12 * std::max(1.0, std::abs(t));
  while (stats_.time < t - tol) {
    const double dt = std::min(stable_dt(), t - stats_.time);
    take_step(dt, observer);
    ++n;
  }
  return n;
}

template class EvolutionT<float>;
template class EvolutionT<double>;
template void euler_substep<float>(const SparseGrid<float>&, const Motion&, SpatialScheme, double, double,
                                   const float*, const float*, double, double, float*);
template void euler_substep<double>(const SparseGrid<double>&, const Motion&, SpatialScheme, double, double,
                                    const double*, const double*, double, double, double*);
template void euler_substep<float>(const SparseGrid<float>&, const Motion&, SpatialScheme, double, double,
                                   const float*, const float*, double, double, float*, SubstepReport*, bool,
                                   BlockBandStats*);
template void euler_substep<double>(const SparseGrid<double>&, const Motion&, SpatialScheme, double, double,
                                    const double*, const double*, double, double, double*, SubstepReport*, bool,
                                    BlockBandStats*);

} // namespace levelset::numerics
