// Mean curvature flow of a sphere (R0 = 1): ns per active voxel per step, reinitialisation
// and band upkeep included, 1 and 2 threads; the shrinking-sphere radius error against
// R(t)^2 = R0^2 - 4 t, after 100 steps and at an equal physical time (t = 0.01, with the
// reinitialisations of a long run); reinitialisation alone; and, with HAVE_OPENVDB, OpenVDB
// 10's LevelSetFilter::meanCurvature on the same sphere and voxel size, with the ratios.
//   build-<you>/tests/bench/levelset_curvature_bench [--benchmark_filter=...]
#include "support/analytic_shapes.h"
#include "levelset/numerics/diagnostics.h"
#include "levelset/numerics/evolution.h"
#include "levelset/base/parallel.h"
#include "levelset/numerics/reinitialize.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <map>

#if defined(HAVE_OPENVDB)
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/global_control.h>
#endif

using namespace levelset;
using namespace levelset::numerics;
using namespace levelset::testing;

namespace {

constexpr double kR0 = 1.0;

/// Process CPU time (all threads), for figures on a machine shared with other jobs.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
/// Steps per benchmark iteration: 20 at h = 1/64, 10 on the 256^3 / 512^3 domains.
int steps_of(int arg) { return arg == 64 ? 20 : 10; }

/// Results kept for the summary printed at exit: ns/voxel/step and radius error per key.
std::map<std::string, std::pair<double, double>>& results() {
  static std::map<std::string, std::pair<double, double>> r;
  return r;
}

GridGeometry sphere_domain(double h) {
  GridGeometry g;
  g.spacing = h;
  g.origin = Vec3(-1.25);
  g.dims = Index3(int(std::ceil(2.5 / h)) + 1);
  return g;
}

/// h from the benchmark argument: 64 -> 1/64; 256 / 512 -> a 256^3 / 512^3 domain of edge 2.5.
double spacing_of(int arg) { return arg == 64 ? 1.0 / 64 : 2.5 / (arg - 1); }

void BM_CurvatureFlow(benchmark::State& state) {
  const double h = spacing_of(int(state.range(0)));
  const int threads = int(state.range(1));
  set_thread_count(threads);
  const SphereShape sphere(Vec3(0.0), kR0, h);
  auto phi = LevelSet::from_source(sphere_domain(h), 3.0, sphere);
  EvolutionOptions opt;
  opt.motion.curvature_coefficient = 1.0;
  opt.accuracy = Accuracy::Low; // curvature only: forward Euler, like OpenVDB's filter
  // Third argument: reinit_every (5 = the default; 20 is more accurate and cheaper at 64+
  // voxels of radius, docs/numerics.md; 0 = only when needed: front moved a voxel or band thin).
  opt.reinit_every = int(state.range(2));
  Evolution evo(phi, opt);
  double seconds = 0.0, voxel_steps = 0.0, cpu = 0.0;
  const int steps = steps_of(int(state.range(0)));
  for (auto _ : state) {
    for (int s = 0; s < steps; ++s) {
      const std::int64_t active = evo.active_voxel_count();
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_seconds();
      evo.step();
      cpu += cpu_seconds() - c0;
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      voxel_steps += double(active);
    }
  }
  const double exact = std::sqrt(kR0 * kR0 - 4.0 * evo.time());
  const double r = radius_stats(zero_crossings(phi), Vec3(0.0)).mean;
  const double ns = 1e9 * seconds / voxel_steps;
  state.counters["ns_per_voxel_step"] = ns;
  state.counters["cpu_ns_per_voxel_step"] = 1e9 * cpu / voxel_steps;
  state.counters["active_voxels"] = double(evo.active_voxel_count());
  state.counters["rel_radius_error"] = std::abs(r - exact) / exact;
  state.counters["steps"] = double(evo.steps());
  state.counters["reinits"] = double(evo.stats().reinitializations);
  state.counters["ms_per_step"] = 1e3 * seconds / double(evo.steps());
  results()["ours h=" + std::to_string(state.range(0)) + " t=" + std::to_string(threads) + " reinit=" +
            std::to_string(state.range(2))] = {ns, std::abs(r - exact) / exact};
  set_thread_count(0);
}
BENCHMARK(BM_CurvatureFlow)
    ->ArgsProduct({{64}, {1, 2}, {5, 20, 0}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK(BM_CurvatureFlow)->ArgsProduct({{256, 512}, {2}, {0}})->Unit(benchmark::kMillisecond)->Iterations(1);

/// Physical time of the equal-time comparison: R goes from 1 to sqrt(0.96) (1.3 voxels at
/// h = 1/64, so an on-demand run reinitialises once): 492 of our steps, 246 of OpenVDB's.
constexpr double kLongTime = 0.01;

/// Curvature flow to the physical time kLongTime (several hundred steps, with the
/// reinitialisations a long run has): wall ns/voxel/step, the error of the mean radius of all
/// zero crossings and their rms deviation from it (the shape error), both relative.
/// Arguments: threads, reinit_every, curvature speed (0: node, 1: extension), band half-width
/// (the node scheme's default 3, or 6, with which and every 5 steps it is second order; the
/// extension takes 5 to keep the band's edge away from the front).
void BM_CurvatureFlowToTime(benchmark::State& state) {
  const double h = 1.0 / 64;
  set_thread_count(int(state.range(0)));
  double seconds = 0.0, voxel_steps = 0.0, error = 0.0, shape = 0.0;
  std::int64_t steps = 0, reinits = 0;
  for (auto _ : state) {
    const SphereShape sphere(Vec3(0.0), kR0, h);
    const bool extension = state.range(2) == 1;
    auto phi = LevelSet::from_source(sphere_domain(h), double(state.range(3)), sphere);
    EvolutionOptions opt;
    opt.motion.curvature_coefficient = 1.0;
    opt.accuracy = Accuracy::Low;
    opt.reinit_every = int(state.range(1));
    opt.curvature_speed = extension ? CurvatureSpeed::Extension : CurvatureSpeed::Node;
    Evolution evo(phi, opt);
    while (evo.time() < kLongTime - 1e-15) {
      const std::int64_t active = evo.active_voxel_count();
      const auto t0 = std::chrono::steady_clock::now();
      evo.step();
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      voxel_steps += double(active);
    }
    // the last step overshoots kLongTime by less than one dt: compare at the time reached
    const double exact = std::sqrt(kR0 * kR0 - 4.0 * evo.time());
    const RadiusStats rs = radius_stats(zero_crossings(phi), Vec3(0.0));
    error = std::abs(rs.mean - exact) / exact;
    shape = rs.rms_deviation / exact;
    steps = evo.steps();
    reinits = evo.stats().reinitializations;
  }
  const double ns = 1e9 * seconds / voxel_steps;
  state.counters["ns_per_voxel_step"] = ns;
  state.counters["steps"] = double(steps);
  state.counters["reinits"] = double(reinits);
  state.counters["rel_radius_error"] = error;
  state.counters["rel_rms_deviation"] = shape;
  results()["ours t=0.01 t=" + std::to_string(state.range(0)) + " reinit=" + std::to_string(state.range(1)) +
            (state.range(2) == 1 ? " extension" : "") +
            (state.range(2) == 0 && state.range(3) != 3 ? " band=" + std::to_string(state.range(3)) : "")] = {ns,
                                                                                                           error};
  set_thread_count(0);
}
BENCHMARK(BM_CurvatureFlowToTime)
    ->ArgsProduct({{2}, {5, 20, 0}, {0}, {3}})
    ->Args({2, 5, 0, 6})
    ->Args({2, 0, 1, 5})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_Reinitialize(benchmark::State& state) {
  const double h = 1.0 / 64;
  set_thread_count(int(state.range(0)));
  const SphereShape sphere(Vec3(0.0), kR0, h);
  auto phi = LevelSet::from_source(sphere_domain(h), 3.0, sphere);
  ReinitOptions opt;
  opt.iterations = 4;
  for (auto _ : state) reinitialize(phi, opt);
  state.counters["ns_per_voxel_iteration"] = benchmark::Counter(
      double(phi.active_voxel_count()) * opt.iterations, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  set_thread_count(0);
}
BENCHMARK(BM_Reinitialize)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

#if defined(HAVE_OPENVDB)
void BM_OpenVdbMeanCurvature(benchmark::State& state) {
  openvdb::initialize();
  const double h = spacing_of(int(state.range(0)));
  const int threads = int(state.range(1));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(float(kR0), openvdb::Vec3f(0.0f), float(h), 3.0f);
  openvdb::tools::LevelSetFilter<openvdb::FloatGrid> filter(*grid);
  double seconds = 0.0, voxel_steps = 0.0, cpu = 0.0;
  std::int64_t steps = 0;
  const int nsteps = steps_of(int(state.range(0)));
  for (auto _ : state) {
    for (int s = 0; s < nsteps; ++s) {
      const double active = double(grid->activeVoxelCount());
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_seconds();
      filter.meanCurvature();
      cpu += cpu_seconds() - c0;
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      voxel_steps += active;
      ++steps;
    }
  }
  // Radius from the zero crossings along the grid axes through the centre (linear interpolation).
  auto acc = grid->getConstAccessor();
  double sum = 0.0;
  int n = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      openvdb::Coord c(0, 0, 0);
      for (int k = 0; k < int(2.0 / h); ++k) {
        openvdb::Coord d = c;
        d[axis] += sgn;
        const float a = acc.getValue(c), b = acc.getValue(d);
        if (a < 0 && b >= 0) {
          sum += (std::abs(c[axis]) + a / (a - b)) * h;
          ++n;
          break;
        }
        c = d;
      }
    }
  const double r = n ? sum / n : 0.0;
  // OpenVDB's step is dt = h^2 / 3 with its mean curvature operator; its time per step in
  // our units (speed -kappa, kappa = 2/R) is found by matching the two conventions below.
  const double t_full = double(steps) * h * h / 3.0;
  const double e_full = std::abs(r - std::sqrt(kR0 * kR0 - 4.0 * t_full)), e_half = std::abs(r - std::sqrt(kR0 * kR0 - 2.0 * t_full));
  const double exact = e_full < e_half ? std::sqrt(kR0 * kR0 - 4.0 * t_full) : std::sqrt(kR0 * kR0 - 2.0 * t_full);
  const double ns = 1e9 * seconds / voxel_steps;
  state.counters["ns_per_voxel_step"] = ns;
  state.counters["cpu_ns_per_voxel_step"] = 1e9 * cpu / voxel_steps;
  state.counters["active_voxels"] = double(grid->activeVoxelCount());
  state.counters["ms_per_step"] = 1e3 * seconds / double(steps);
  state.counters["rel_radius_error"] = std::abs(r - exact) / exact;
  results()["openvdb h=" + std::to_string(state.range(0)) + " t=" + std::to_string(threads)] = {ns, std::abs(r - exact) / exact};
}
BENCHMARK(BM_OpenVdbMeanCurvature)->ArgsProduct({{64}, {1, 2}})->Unit(benchmark::kMillisecond)->Iterations(5);

/// An OpenVDB level set read node for node (our grid's nodes are multiples of h, as are
/// OpenVDB's index coordinates for a sphere at the origin).
class VdbGridSource final : public SdfSource {
public:
  VdbGridSource(const openvdb::FloatGrid& grid, double h, double radius)
      : grid_(grid), h_(h), seeds_(Vec3(0.0), radius, h) {}
  const std::vector<Vec3>& seed_points() const override { return seeds_.seed_points(); }
  double signed_distance(const Vec3& p) const override {
    auto acc = grid_.getConstAccessor(); // one per call: thread-safe
    return acc.getValue(openvdb::Coord(int(std::lround(p.x / h_)), int(std::lround(p.y / h_)), int(std::lround(p.z / h_))));
  }

private:
  const openvdb::FloatGrid& grid_;
  double h_;
  SphereShape seeds_;
};

/// OpenVDB to the same physical time as BM_CurvatureFlowToTime. Its filter moves a sphere by
/// R^2 = R0^2 - 2 t_vdb with t_vdb = steps h^2 / 3 (matched in BM_OpenVdbMeanCurvature), so one
/// of its steps is h^2 / 6 of our time (speed -kappa, R^2 = R0^2 - 4 t): 246 steps to 0.01.
void BM_OpenVdbMeanCurvatureToTime(benchmark::State& state) {
  openvdb::initialize();
  const double h = 1.0 / 64;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(0)));
  double seconds = 0.0, voxel_steps = 0.0, error = 0.0, shape = 0.0;
  const int steps = int(std::lround(kLongTime / (h * h / 6.0)));
  for (auto _ : state) {
    auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(float(kR0), openvdb::Vec3f(0.0f), float(h), 3.0f);
    openvdb::tools::LevelSetFilter<openvdb::FloatGrid> filter(*grid);
    for (int s = 0; s < steps; ++s) {
      const double active = double(grid->activeVoxelCount());
      const auto t0 = std::chrono::steady_clock::now();
      filter.meanCurvature();
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      voxel_steps += active;
    }
    const double exact = std::sqrt(kR0 * kR0 - 4.0 * double(steps) * h * h / 6.0);
    // its values copied node for node into our level set, so both are measured alike
    const VdbGridSource copy(*grid, h, exact);
    const RadiusStats rs = radius_stats(zero_crossings(LevelSet::from_source(sphere_domain(h), 3.0, copy)), Vec3(0.0));
    error = std::abs(rs.mean - exact) / exact;
    shape = rs.rms_deviation / exact;
  }
  const double ns = 1e9 * seconds / voxel_steps;
  state.counters["ns_per_voxel_step"] = ns;
  state.counters["steps"] = double(steps);
  state.counters["rel_radius_error"] = error;
  state.counters["rel_rms_deviation"] = shape;
  results()["openvdb t=0.01 t=" + std::to_string(state.range(0))] = {ns, error};
}
BENCHMARK(BM_OpenVdbMeanCurvatureToTime)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_OpenVdbMeanCurvature)->ArgsProduct({{256, 512}, {2}})->Unit(benchmark::kMillisecond)->Iterations(1);
#endif

} // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\n%-34s %18s %18s\n", "run", "ns/voxel/step", "rel. radius error");
  for (const auto& [key, v] : results()) std::printf("%-34s %18.1f %18.2e\n", key.c_str(), v.first, v.second);
  for (const char* run : {"0", "5", "20", "5 band=6", "0 extension"}) {
    const auto ours = results().find(std::string("ours t=0.01 t=2 reinit=") + run);
    const auto vdb = results().find("openvdb t=0.01 t=2");
    if (ours != results().end() && vdb != results().end())
      std::printf("to t=0.01 (equal physical time), 2 threads, reinit_every %s: OpenVDB / ours = %.2f "
                  "(time), %.2f (error of the mean radius)\n",
                  run, vdb->second.first / ours->second.first, vdb->second.second / ours->second.second);
  }
  for (const char* size : {"64", "256", "512"})
    for (int t : {1, 2})
      for (int reinit : {0, 5, 20}) {
        const auto ours = results().find(std::string("ours h=") + size + " t=" + std::to_string(t) +
                                         " reinit=" + std::to_string(reinit));
        const auto vdb = results().find(std::string("openvdb h=") + size + " t=" + std::to_string(t));
        if (ours != results().end() && vdb != results().end())
          std::printf("%s, %d thread(s), reinit_every %d: OpenVDB / ours = %.2f (time), %.2f (error)\n",
                      std::string(size) == "64" ? "h=1/64" : (std::string(size) + "^3").c_str(), t, reinit,
                      vdb->second.first / ours->second.first, vdb->second.second / ours->second.second);
      }
  return 0;
}
