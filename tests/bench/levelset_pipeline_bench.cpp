// The first evolution end to end on the shared 3D star: SurfelSdf -> LevelSet -> curvature
// flow with surfel tracking until mean curvature >= 0 at every surfel, at h = 1/64 on
// 2 threads (reference: OpenVDB needs 379 steps / 158 s for the same task).
// Run: build/tests/bench/levelset_pipeline_bench --benchmark_repetitions=3
// Counters: steps, seconds_sdf, seconds_evolve, ns_per_voxel_step, active_voxels (medians
// over repetitions with --benchmark_report_aggregates_only=true).
#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/base/parallel.h"
#include "support/xyzn_test_io.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

using Model = levelset::testing::XyznModel;

const Model& star() {
  static const Model m = levelset::testing::load_xyzn(std::string(SURFELTEX_TEST_DATA_DIR) + "/models/star.xyzn");
  return m;
}

void run_star(benchmark::State& state, levelset::numerics::Accuracy accuracy) {
  const Model& m = star();
  levelset::set_thread_count(int(state.range(1)));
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
  state.counters["peak_rss_mb"] = last.peak_rss_mb;
}

void BM_StarToNonnegativeCurvature(benchmark::State& state) { run_star(state, levelset::numerics::Accuracy::High); }
void BM_StarToNonnegativeCurvatureLow(benchmark::State& state) { run_star(state, levelset::numerics::Accuracy::Low); }

} // namespace

// args: cells per unit length (1/h), threads
BENCHMARK(BM_StarToNonnegativeCurvature)->Args({64, 2})->Args({64, 1})->Args({32, 2})
    ->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_StarToNonnegativeCurvatureLow)->Args({64, 2})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

BENCHMARK_MAIN();
