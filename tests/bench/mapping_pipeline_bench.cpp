// Time per stage of the texture-mapping pipeline on the shared models:
// read -> parameterize (first evolution + sphere projection) -> quality -> anchors -> lookup -> render.
// Each benchmark checks what it times (all surfels mapped). Run by hand:
//   build/tests/bench/mapping_pipeline_bench [--benchmark_filter=...]
// SURFELTEX_BENCH_MODEL=igea (default: bunny_coarse) picks the model of the whole-pipeline case.
#include "levelset/mapping/pipeline.h"
#include "levelset/mapping/quality.h"
#include "levelset/mapping/render.h"
#include "levelset/mapping/surfel_model.h"
#include "levelset/mapping/texture_mapper.h"
#include "levelset/mapping/textures.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>

namespace lm = levelset::mapping;

namespace {

std::string model_path(const std::string& name) {
  return std::string(SURFELTEX_SHARED_DATA_DIR) + "/models/" + name + ".xyzn";
}

const lm::SurfelModel& model(const std::string& name) {
  static std::map<std::string, lm::SurfelModel> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, lm::read_xyzn(model_path(name))).first;
  return it->second;
}

void check(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(what);
}

/// Sphere projection only (identity first evolution), per model and projection.
void BM_SphereProjection(benchmark::State& state, const std::string& name, lm::SphereProjection projection) {
  const lm::SurfelModel& m = model(name);
  lm::ParameterizationOptions o;
  o.projection = projection;
  for (auto _ : state) {
    const lm::Parameterization p = lm::parameterize({m.positions, m.normals}, o);
    check(p.size() == m.size(), "not all surfels mapped");
    benchmark::DoNotOptimize(p.directions.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(m.size()));
}

void BM_Quality(benchmark::State& state, const std::string& name) {
  const lm::SurfelModel& m = model(name);
  const lm::Parameterization p = lm::parameterize({m.positions, m.normals});
  const lm::TriangleMesh mesh = lm::read_off(std::string(SURFELTEX_SHARED_DATA_DIR) + "/models/" + name + ".off");
  for (auto _ : state) {
    const lm::QualityReport q = lm::measure_quality(m.positions, m.normals, p.directions, &mesh);
    check(q.mapped == m.size(), "not all surfels mapped");
    benchmark::DoNotOptimize(q.local_foldovers);
  }
}

void BM_MapAndLookup(benchmark::State& state, const std::string& name) {
  const lm::SurfelModel& m = model(name);
  const lm::Parameterization p = lm::parameterize({m.positions, m.normals});
  lm::TextureSet textures;
  textures.load(0, std::string(SURFELTEX_SHARED_DATA_DIR) + "/textures/earth.jpg");
  for (auto _ : state) {
    const lm::SurfelMapping mapping = lm::map_coordinates(p, {});
    const auto footprints = lm::texture_footprints(m.positions, m.radii, mapping);
    const auto colours = lm::lookup_colours(mapping, textures, footprints);
    check(colours.size() == m.size(), "colour count");
  }
}

void BM_Render(benchmark::State& state, const std::string& name) {
  const lm::SurfelModel& m = model(name);
  lm::RenderOptions o;
  for (auto _ : state) {
    const lm::RgbImage img = lm::render_surfels({&m.positions, &m.normals, &m.radii, nullptr}, o);
    check(img.covered() > 1000, "nothing rendered");
  }
}

/// The whole `surfeltex run` pipeline with the first evolution, reporting seconds per stage as counters.
void BM_Pipeline(benchmark::State& state) {
  const char* env = std::getenv("SURFELTEX_BENCH_MODEL");
  const std::string name = env != nullptr ? env : "bunny_coarse";
  const lm::SurfelModel& m = model(name);
  lm::PipelineOptions o;
  o.resolution = int(state.range(0));
  o.max_steps = 2000; // as surfeltex's default
  using Clock = std::chrono::steady_clock;
  double evolve = 0, project = 0, repair = 0, mapping_s = 0;
  for (auto _ : state) {
    const lm::ModelParameterization r = lm::parameterize_model(m, o);
    const auto t1 = Clock::now();
    const lm::SurfelMapping mapping = lm::map_coordinates(r.param, {});
    const auto t2 = Clock::now();
    check(r.param.size() == m.size(), "not all surfels mapped");
    evolve += r.evolution.seconds_sdf + r.evolution.seconds_evolve;
    project += r.seconds_projection;
    repair += r.repair.seconds;
    state.counters["folded_before_repair"] = double(r.repair.folded_before);
    state.counters["folded_after_repair"] = double(r.repair.folded_after);
    mapping_s += std::chrono::duration<double>(t2 - t1).count();
    state.counters["steps"] = double(r.evolution.steps);
  }
  const double n = double(state.iterations());
  state.counters["s_first_evolution"] = evolve / n;
  state.counters["s_sphere_projection"] = project / n;
  state.counters["s_repair"] = repair / n;
  state.counters["s_mapping"] = mapping_s / n;
  state.SetLabel(name);
}

} // namespace

BENCHMARK_CAPTURE(BM_SphereProjection, sphere, std::string("sphere"), lm::SphereProjection::Radial);
BENCHMARK_CAPTURE(BM_SphereProjection, igea, std::string("igea"), lm::SphereProjection::Radial);
BENCHMARK_CAPTURE(BM_SphereProjection, tutte_bunny, std::string("bunny"), lm::SphereProjection::Tutte)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereProjection, tutte_igea, std::string("igea"), lm::SphereProjection::Tutte)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereProjection, tutte_camel, std::string("camel"), lm::SphereProjection::Tutte)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereProjection, hierarchical_camel, std::string("camel"), lm::SphereProjection::Hierarchical)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Quality, bunny_coarse, std::string("bunny_coarse"));
BENCHMARK_CAPTURE(BM_Quality, igea, std::string("igea"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MapAndLookup, igea, std::string("igea"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, igea, std::string("igea"))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Pipeline)->Arg(48)->Arg(64)->Unit(benchmark::kSecond)->Iterations(1);

BENCHMARK_MAIN();
