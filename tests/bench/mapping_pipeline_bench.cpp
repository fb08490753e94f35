// Time per stage of the texture-mapping pipeline on real models:
// read -> parameterize (first evolution + sphere projection) -> quality -> anchors -> lookup -> render.
// Each benchmark checks what it times (all surfels mapped). Run by hand:
//   build/tests/bench/mapping_pipeline_bench [--benchmark_filter=...]
// SURFELTEX_BENCH_MODEL=igea (default: bunny_coarse) picks the model of the whole-pipeline case.
// Models not in tests/data/models (bunny, igea) are read from the folder SURFELTEX_EXTRA_MODELS
// names; without it, their cases are skipped with a message.
#include "levelset/spheremap/pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/surfels/mesh.h"
#include "levelset/surfels/xyzn.h"
#include "levelset/texturemap/map.h"
#include "levelset/texturemap/render.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

namespace su = levelset::surfels;
namespace sm = levelset::spheremap;
namespace tx = levelset::texturemap;

namespace {

/// NAME.EXT from tests/data/models, else from $SURFELTEX_EXTRA_MODELS; empty when neither has it.
std::string model_file(const std::string& name, const std::string& ext) {
  namespace fs = std::filesystem;
  const fs::path bundled = fs::path(SURFELTEX_TEST_DATA_DIR) / "models" / (name + ext);
  if (fs::exists(bundled)) return bundled.string();
  if (const char* extra = std::getenv("SURFELTEX_EXTRA_MODELS")) {
    const fs::path p = fs::path(extra) / (name + ext);
    if (fs::exists(p)) return p.string();
  }
  return {};
}

/// The model NAME, or nullptr (and the benchmark skipped with a message) when it is absent.
const su::SurfelCloud* model(benchmark::State& state, const std::string& name) {
  static std::map<std::string, su::SurfelCloud> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const std::string path = model_file(name, ".xyzn");
    if (path.empty()) {
      state.SkipWithError((name + ".xyzn is not bundled: set SURFELTEX_EXTRA_MODELS to a folder holding it").c_str());
      return nullptr;
    }
    it = cache.emplace(name, su::read_xyzn(path)).first;
  }
  return &it->second;
}

void check(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(what);
}

/// Sphere projection only (identity first evolution), per model and projection.
void BM_SphereProjection(benchmark::State& state, const std::string& name, sm::SphereProjection projection) {
  const su::SurfelCloud* found = model(state, name);
  if (found == nullptr) return;
  const su::SurfelCloud& m = *found;
  sm::ParameterizationOptions o;
  o.projection = projection;
  for (auto _ : state) {
    const sm::Parameterization p = sm::parameterize({m.positions, m.normals}, o);
    check(p.size() == m.size(), "not all surfels mapped");
    benchmark::DoNotOptimize(p.directions.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(m.size()));
}

void BM_Quality(benchmark::State& state, const std::string& name) {
  const su::SurfelCloud* found = model(state, name);
  if (found == nullptr) return;
  const su::SurfelCloud& m = *found;
  const std::string off = model_file(name, ".off");
  if (off.empty()) {
    state.SkipWithError((name + ".off is missing beside " + name + ".xyzn").c_str());
    return;
  }
  const sm::Parameterization p = sm::parameterize({m.positions, m.normals});
  const su::TriangleMesh mesh = su::read_off(off);
  for (auto _ : state) {
    const sm::QualityReport q = sm::measure_quality(m.positions, m.normals, p.directions, &mesh);
    check(q.mapped == m.size(), "not all surfels mapped");
    benchmark::DoNotOptimize(q.folded);
  }
}

void BM_MapAndLookup(benchmark::State& state, const std::string& name) {
  const su::SurfelCloud* found = model(state, name);
  if (found == nullptr) return;
  const su::SurfelCloud& m = *found;
  const sm::Parameterization p = sm::parameterize({m.positions, m.normals});
  tx::TextureSet textures;
  textures.load(0, std::string(SURFELTEX_TEST_DATA_DIR) + "/textures/earth.jpg");
  for (auto _ : state) {
    const tx::MapResult result = tx::map_textures(m, p, {}, textures);
    check(result.colours.size() == m.size(), "colour count");
  }
}

void BM_Render(benchmark::State& state, const std::string& name) {
  const su::SurfelCloud* found = model(state, name);
  if (found == nullptr) return;
  const su::SurfelCloud& m = *found;
  tx::RenderOptions o;
  for (auto _ : state) {
    const tx::RgbImage img = tx::render_surfels({&m.positions, &m.normals, &m.radii, nullptr}, o);
    check(img.covered() > 1000, "nothing rendered");
  }
}

/// The whole `surfeltex run` pipeline with the first evolution, reporting seconds per stage as counters.
void BM_Pipeline(benchmark::State& state) {
  const char* env = std::getenv("SURFELTEX_BENCH_MODEL");
  const std::string name = env != nullptr ? env : "bunny_coarse";
  const su::SurfelCloud* found = model(state, name);
  if (found == nullptr) return;
  const su::SurfelCloud& m = *found;
  sm::PipelineOptions o;
  o.resolution = int(state.range(0));
  o.max_steps = 2000; // as surfeltex's default
  using Clock = std::chrono::steady_clock;
  double evolve = 0, project = 0, repair = 0, mapping_s = 0;
  for (auto _ : state) {
    const sm::ModelParameterization r = sm::parameterize_model(m, o);
    const auto t1 = Clock::now();
    const tx::SurfelMapping mapping = tx::map_coordinates(r.param, {});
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

BENCHMARK_CAPTURE(BM_SphereProjection, sphere, std::string("sphere"), sm::SphereProjection::Radial);
BENCHMARK_CAPTURE(BM_SphereProjection, igea, std::string("igea"), sm::SphereProjection::Radial);
BENCHMARK_CAPTURE(BM_SphereProjection, tutte_bunny, std::string("bunny"), sm::SphereProjection::Tutte)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereProjection, tutte_igea, std::string("igea"), sm::SphereProjection::Tutte)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereProjection, tutte_camel, std::string("camel"), sm::SphereProjection::Tutte)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereProjection, hierarchical_camel, std::string("camel"), sm::SphereProjection::Hierarchical)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Quality, bunny_coarse, std::string("bunny_coarse"));
BENCHMARK_CAPTURE(BM_Quality, igea, std::string("igea"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MapAndLookup, igea, std::string("igea"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, igea, std::string("igea"))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Pipeline)->Arg(48)->Arg(64)->Unit(benchmark::kSecond)->Iterations(1);

BENCHMARK_MAIN();
