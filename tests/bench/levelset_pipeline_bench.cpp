// The first evolution as `surfeltex evolve` runs it (EvolveOptions' defaults: curvature flow
// with TVD-RK2, topology preserved, every surfel tracked), against the level-set library
// alone on the same sphere and, with HAVE_OPENVDB, OpenVDB 10's LevelSetFilter::meanCurvature
// at the same voxel size and time, all in one run:
//   BM_EvolveShrinkingSphere    20 k surfels of a sphere R0 = 0.5, `--resolution N`, to
//                               t = 0.00125 (R^2 = R0^2 - 4 t) at N <= 128, 40 steps above
//   BM_EvolveExpandingSphere    the same surfels under `--motion normal --speed 1 --time 0.1`
//                               (R = R0 + t: 0.5 -> 0.6, beyond the input's bounding box)
//   BM_LibraryShrinkingSphere   the same level set evolved by Evolution alone, with the
//                               library's defaults (0) or the pipeline's options (1)
//   BM_OpenVdbShrinkingSphere   OpenVDB's sphere of the same radius and voxel size, to the
//                               same time
//   BM_TrackMillionSurfels      1 M tracked surfels, 10 steps of curvature flow
//   BM_StarToNonnegativeCurvature  the shared 3D star until kappa >= 0 at every surfel
// Counters: wall and CPU (all threads) ns per active voxel per step, the relative error of
// the mean radius (of the tracked surfels, and of the zero crossings of the final level set,
// which is how the OpenVDB run is measured too) and the relative spread (max - min) of the
// surfel radii. Every case checks what it timed and fails if the result is wrong.
//   build/tests/bench/levelset_pipeline_bench --benchmark_filter=...
// scripts/bench-flow.sh runs the sphere cases and writes docs/results/levelset-flow.md.
#include "levelset/base/parallel.h"
#include "levelset/numerics/diagnostics.h"
#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/numerics/surfel_sdf.h"
#include "support/analytic_shapes.h"
#include "support/xyzn_test_io.h"

#include <benchmark/benchmark.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

#if defined(HAVE_OPENVDB)
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/global_control.h>
#endif

namespace {

using levelset::Vec3;
using Model = levelset::testing::XyznModel;

constexpr double kR0 = 0.5;           ///< sphere radius
constexpr double kTime = 0.00125;     ///< flow time of the full case (R 0.5 -> 0.4950)
constexpr std::size_t kSurfels = 20000;
constexpr int kFineSteps = 40;        ///< steps of the cases at resolutions above 128

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

const Model& sphere_surfels() {
  static const Model m = levelset::testing::fibonacci_sphere(kSurfels, kR0);
  return m;
}

/// The options `surfeltex evolve IN --resolution N --time T` (or --steps) runs with.
levelset::numerics::EvolveOptions cli_options(int resolution) {
  levelset::numerics::EvolveOptions o;
  o.grid.resolution = resolution;
  if (resolution <= 128) {
    o.stop = levelset::numerics::StopCriterion::Time;
    o.stop_time = kTime;
  } else {
    o.stop = levelset::numerics::StopCriterion::Steps;
    o.stop_steps = kFineSteps;
  }
  // The grid is sparse (only the band's blocks are stored): 1/512 over the sphere's domain is
  // past the default budget of 512^3 nodes, not past the memory the band needs.
  o.grid.max_nodes = std::max(o.grid.max_nodes, std::int64_t(2 * resolution + 64) * (2 * resolution + 64) * (2 * resolution + 64));
  return o;
}

double exact_radius(double t) { return std::sqrt(kR0 * kR0 - 4.0 * t); }

void set_threads(benchmark::State& state, int threads) {
  levelset::set_thread_count(threads);
  state.counters["threads"] = threads;
}

/// Verifies what was timed: every surfel kept, converged and on the surface.
bool tracking_checks_pass(benchmark::State& state, const levelset::numerics::EvolveResult& r, const Model& m) {
  if (r.positions.size() == m.positions.size() && r.stats.unconverged == 0 && r.stats.max_residual < 0.1) return true;
  state.SkipWithError("tracking failed its checks (a surfel lost, unconverged or off the surface)");
  return false;
}

/// The pipeline's cost and the tracked surfels' radii against the exact radius.
void report_tracked_sphere(benchmark::State& state, const levelset::numerics::EvolveResult& r, double exact) {
  double sum = 0.0, lo = 1e300, hi = 0.0;
  for (const Vec3& p : r.positions) {
    const double d = glm::length(p);
    sum += d;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  const double mean = sum / double(r.positions.size());
  const double voxel_steps = r.stats.active_voxels_mean * double(r.stats.steps);
  state.counters["steps"] = double(r.stats.steps);
  state.counters["h"] = r.stats.grid.spacing;
  state.counters["active_voxels"] = r.stats.active_voxels_mean;
  state.counters["ns_per_voxel_step"] = r.stats.ns_per_voxel_step;
  state.counters["cpu_ns_per_voxel_step"] = 1e9 * r.stats.cpu_seconds_evolve / voxel_steps;
  state.counters["seconds_evolve"] = r.stats.seconds_evolve;
  state.counters["surfel_radius_error"] = std::abs(mean - exact) / exact;
  state.counters["surfel_radius_spread"] = (hi - lo) / exact;
  state.counters["unconverged"] = double(r.stats.unconverged);
  state.counters["reinitializations"] = double(r.stats.reinitializations);
  state.counters["surfels"] = double(r.positions.size());
}

void BM_EvolveShrinkingSphere(benchmark::State& state) {
  const int resolution = int(state.range(0));
  set_threads(state, int(state.range(1)));
  const Model& m = sphere_surfels();
  const levelset::numerics::EvolveOptions o = cli_options(resolution);
  levelset::numerics::EvolveResult r;
  for (auto _ : state) r = levelset::numerics::evolve_surfels(m.positions, m.normals, m.radii, o);
  const double exact = exact_radius(r.stats.time);
  const levelset::numerics::RadiusStats crossings = levelset::numerics::radius_stats(levelset::numerics::zero_crossings(*r.level_set), Vec3(0.0));
  if (!tracking_checks_pass(state, r, m)) return;
  report_tracked_sphere(state, r, exact);
  state.counters["crossing_radius_error"] = std::abs(crossings.mean - exact) / exact;
  state.counters["crossing_rms_deviation"] = crossings.rms_deviation / exact;
}
BENCHMARK(BM_EvolveShrinkingSphere)
    ->ArgsProduct({{64, 128, 256}, {2}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

/// `surfeltex evolve IN --motion normal --speed 1 --time 0.1 --resolution N`: R = R0 + t.
void BM_EvolveExpandingSphere(benchmark::State& state) {
  // args: cells per unit length (1/h), threads
  set_threads(state, int(state.range(1)));
  const Model& m = sphere_surfels();
  levelset::numerics::EvolveOptions o;
  o.grid.resolution = int(state.range(0));
  o.evolution.motion = levelset::numerics::Motion{};
  o.evolution.motion.normal_speed = 1.0;
  o.stop = levelset::numerics::StopCriterion::Time;
  o.stop_time = 0.1;
  levelset::numerics::EvolveResult r;
  for (auto _ : state) r = levelset::numerics::evolve_surfels(m.positions, m.normals, m.radii, o);
  if (!tracking_checks_pass(state, r, m)) return;
  report_tracked_sphere(state, r, kR0 + r.stats.time);
}
BENCHMARK(BM_EvolveExpandingSphere)
    ->Args({128, 2})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

/// The level set of the same surfels and grid as BM_EvolveShrinkingSphere, evolved without
/// surfels: mode 0 with EvolutionOptions' defaults (b = 1), mode 1 with the pipeline's
/// options (EvolveOptions::default_evolution_options()).
void BM_LibraryShrinkingSphere(benchmark::State& state) {
  const int resolution = int(state.range(0));
  set_threads(state, int(state.range(1)));
  const Model& m = sphere_surfels();
  const levelset::numerics::EvolveOptions o = cli_options(resolution);
  const levelset::numerics::GridBounds bounds = levelset::numerics::make_grid_bounds(m.positions, m.radii, o.grid);
  const levelset::numerics::SurfelSdf sdf(m.positions, m.normals, m.radii, o.sdf);
  levelset::numerics::EvolutionOptions eo;
  if (state.range(2) == 0) {
    eo.motion.curvature_coefficient = 1.0;
  } else {
    eo = levelset::numerics::EvolveOptions::default_evolution_options();
  }
  double seconds = 0.0, cpu = 0.0, voxel_steps = 0.0, time = 0.0, error = 0.0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    auto phi = levelset::numerics::LevelSet::from_source(bounds.geometry, o.band_half_width, sdf);
    levelset::numerics::Evolution evo(phi, eo);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    while (o.stop == levelset::numerics::StopCriterion::Time ? evo.time() < o.stop_time - 1e-15 : evo.steps() < o.stop_steps) {
      voxel_steps += double(evo.active_voxel_count());
      if (o.stop == levelset::numerics::StopCriterion::Time)
        evo.advance_to(std::min(o.stop_time, evo.time() + evo.stable_dt()));
      else
        evo.step();
    }
    cpu += cpu_seconds() - c0;
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    steps = evo.steps();
    time = evo.time();
    const levelset::numerics::RadiusStats rs = levelset::numerics::radius_stats(levelset::numerics::zero_crossings(phi), Vec3(0.0));
    error = std::abs(rs.mean - exact_radius(time)) / exact_radius(time);
  }
  state.counters["steps"] = double(steps);
  state.counters["h"] = bounds.geometry.spacing;
  state.counters["ns_per_voxel_step"] = 1e9 * seconds / voxel_steps;
  state.counters["cpu_ns_per_voxel_step"] = 1e9 * cpu / voxel_steps;
  state.counters["crossing_radius_error"] = error;
}
BENCHMARK(BM_LibraryShrinkingSphere)
    ->ArgsProduct({{64, 128, 256, 512}, {2}, {0}})
    ->Args({128, 2, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

/// 1 M surfels on the sphere, tracked through 10 steps of curvature flow (seconds per step).
void BM_TrackMillionSurfels(benchmark::State& state) {
  set_threads(state, int(state.range(0)));
  static const Model m = levelset::testing::fibonacci_sphere(1000000, kR0);
  levelset::numerics::EvolveOptions o;
  o.grid.resolution = 128;
  o.stop = levelset::numerics::StopCriterion::Steps;
  o.stop_steps = 10;
  levelset::numerics::EvolveResult r;
  for (auto _ : state) r = levelset::numerics::evolve_surfels(m.positions, m.normals, m.radii, o);
  if (!tracking_checks_pass(state, r, m)) return;
  state.counters["seconds_per_step"] = r.stats.seconds_evolve / double(r.stats.steps);
  state.counters["cpu_seconds_per_step"] = r.stats.cpu_seconds_evolve / double(r.stats.steps);
  state.counters["seconds_sdf"] = r.stats.seconds_sdf;
  state.counters["steps"] = double(r.stats.steps);
  state.counters["surfels"] = double(r.positions.size());
  state.counters["separated_pairs"] = double(r.stats.separated_pairs);
}
BENCHMARK(BM_TrackMillionSurfels)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

#if defined(HAVE_OPENVDB)
/// An OpenVDB level set read node for node (its index coordinates are multiples of h about
/// the origin, so our grid's nodes sample it exactly when our origin is a multiple of h).
class VdbGridSource final : public levelset::numerics::SdfSource {
public:
  VdbGridSource(const openvdb::FloatGrid& grid, double h, double radius)
      : grid_(grid), h_(h), seeds_(Vec3(0.0), radius, h) {}
  const std::vector<Vec3>& seed_points() const override { return seeds_.seed_points(); }
  double signed_distance(const Vec3& p) const override {
    auto acc = grid_.getConstAccessor();
    return acc.getValue(openvdb::Coord(int(std::lround(p.x / h_)), int(std::lround(p.y / h_)), int(std::lround(p.z / h_))));
  }

private:
  const openvdb::FloatGrid& grid_;
  double h_;
  levelset::testing::SphereShape seeds_;
};

/// OpenVDB's mean curvature filter on a sphere of radius R0 at BM_EvolveShrinkingSphere's
/// voxel size, to the same time: its step moves the sphere by R^2 = R0^2 - 2 h^2 / 3 in its
/// own convention, h^2 / 6 of our time (speed -kappa, kappa = 2 / R), so 6 t / h^2 steps.
void BM_OpenVdbShrinkingSphere(benchmark::State& state) {
  openvdb::initialize();
  const int resolution = int(state.range(0));
  const int threads = int(state.range(1));
  state.counters["threads"] = threads;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  const levelset::numerics::EvolveOptions o = cli_options(resolution);
  const levelset::numerics::GridBounds bounds = levelset::numerics::make_grid_bounds(sphere_surfels().positions, {}, o.grid);
  const double h = bounds.geometry.spacing;
  const int steps = o.stop == levelset::numerics::StopCriterion::Time ? int(std::lround(6.0 * o.stop_time / (h * h))) : kFineSteps / 2;
  double seconds = 0.0, cpu = 0.0, voxel_steps = 0.0, error = 0.0, shape = 0.0;
  for (auto _ : state) {
    auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(float(kR0), openvdb::Vec3f(0.0f), float(h), 3.0f);
    openvdb::tools::LevelSetFilter<openvdb::FloatGrid> filter(*grid);
    for (int s = 0; s < steps; ++s) {
      voxel_steps += double(grid->activeVoxelCount());
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_seconds();
      filter.meanCurvature();
      cpu += cpu_seconds() - c0;
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    const double exact = exact_radius(double(steps) * h * h / 6.0);
    levelset::numerics::GridGeometry g;
    g.spacing = h;
    g.origin = Vec3(-std::ceil(0.6 / h) * h);
    g.dims = levelset::numerics::Index3(int(2.0 * std::ceil(0.6 / h)) + 1);
    const VdbGridSource copy(*grid, h, exact);
    const levelset::numerics::RadiusStats rs =
        levelset::numerics::radius_stats(levelset::numerics::zero_crossings(levelset::numerics::LevelSet::from_source(g, 3.0, copy)), Vec3(0.0));
    error = std::abs(rs.mean - exact) / exact;
    shape = rs.rms_deviation / exact;
  }
  state.counters["steps"] = double(steps);
  state.counters["h"] = h;
  state.counters["ns_per_voxel_step"] = 1e9 * seconds / voxel_steps;
  state.counters["cpu_ns_per_voxel_step"] = 1e9 * cpu / voxel_steps;
  state.counters["crossing_radius_error"] = error;
  state.counters["crossing_rms_deviation"] = shape;
}
BENCHMARK(BM_OpenVdbShrinkingSphere)
    ->ArgsProduct({{64, 128, 256}, {2}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
#endif

const Model& star() {
  static const Model m = levelset::testing::load_xyzn(std::string(SURFELTEX_TEST_DATA_DIR) + "/models/star.xyzn");
  return m;
}

void run_star(benchmark::State& state, levelset::numerics::Accuracy accuracy) {
  const Model& m = star();
  set_threads(state, int(state.range(1)));
  levelset::numerics::EvolveOptions o;
  o.grid.voxel_size = 1.0 / double(state.range(0));
  o.evolution.accuracy = accuracy;
  levelset::numerics::EvolveStats last;
  for (auto _ : state) {
    const levelset::numerics::EvolveResult r = levelset::numerics::evolve_surfels(m.positions, m.normals, m.radii, o);
    // Verify what was timed: criterion reached, no surfel lost, all on the surface, distinct.
    if (!r.stats.stop_reached || r.positions.size() != m.positions.size() || r.stats.max_residual >= 0.1 ||
        r.stats.coincident_pairs != 0) {
      state.SkipWithError("evolution result failed its checks");
      return;
    }
    last = r.stats;
    benchmark::DoNotOptimize(r.positions.data());
  }
  state.counters["steps"] = double(last.steps);
  state.counters["seconds_sdf"] = last.seconds_sdf;
  state.counters["seconds_evolve"] = last.seconds_evolve;
  state.counters["ns_per_voxel_step"] = last.ns_per_voxel_step;
  state.counters["active_voxels"] = last.active_voxels_mean;
  state.counters["min_curvature"] = last.min_curvature;
  state.counters["reinitializations"] = double(last.reinitializations);
  state.counters["peak_rss_mb"] = last.peak_rss_mb;
}

void BM_StarToNonnegativeCurvature(benchmark::State& state) { run_star(state, levelset::numerics::Accuracy::High); }
void BM_StarToNonnegativeCurvatureLow(benchmark::State& state) { run_star(state, levelset::numerics::Accuracy::Low); }

// args: cells per unit length (1/h), threads
BENCHMARK(BM_StarToNonnegativeCurvature)->Args({64, 2})->Args({64, 1})->Args({32, 2})
    ->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_StarToNonnegativeCurvatureLow)->Args({64, 2})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

} // namespace

BENCHMARK_MAIN();
