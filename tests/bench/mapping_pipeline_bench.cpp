// Time per stage of the texture-mapping pipeline on real models:
// read -> parameterize (first evolution + sphere projection) -> quality -> anchors -> lookup -> render.
// Each benchmark checks what it times (all surfels mapped). Run by hand:
//   build/tests/bench/mapping_pipeline_bench [--benchmark_filter=...]
// SURFELTEX_BENCH_MODEL=igea (default: bunny_coarse) picks the model of the whole-pipeline case.
// Models not in tests/data/models (bunny, igea) are read from the folder SURFELTEX_EXTRA_MODELS
// names; without it, their cases are skipped with a message.
#include "levelset/mapping/pipeline.h"
#include "levelset/mapping/quality.h"
#include "levelset/mapping/render.h"
#include "levelset/mapping/surfel_model.h"
#include "levelset/mapping/texture_mapper.h"
#include "levelset/mapping/textures.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

namespace lm = levelset::mapping;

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
const lm::SurfelModel* model(benchmark::State& state, const std::string& name) {
  static std::map<std::string, lm::SurfelModel> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const std::string path = model_file(name, ".xyzn");
    if (path.empty()) {
      state.SkipWithError((name + ".xyzn is not bundled: set SURFELTEX_EXTRA_MODELS to a folder holding it").c_str());
      return nullptr;
    }
    it = cache.emplace(name, lm::read_xyzn(path)).first;
  }
  return &it->second;
}

void check(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(what);
}

/// Sphere projection only (identity first evolution), per model and projection.
void BM_SphereProjection(benchmark::State& state, const std::string& name, lm::SphereProjection projection) {
  const lm::SurfelModel* found = model(state, name);
  if (found == nullptr) return;
  const lm::SurfelModel& m = *found;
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
  const lm::SurfelModel* found = model(state, name);
  if (found == nullptr) return;
  const lm::SurfelModel& m = *found;
  const std::string off = model_file(name, ".off");
  if (off.empty()) {
    state.SkipWithError((name + ".off is missing beside " + name + ".xyzn").c_str());
    return;
  }
  const lm::Parameterization p = lm::parameterize({m.positions, m.normals});
  const lm::TriangleMesh mesh = lm::read_off(off);
  for (auto _ : state) {
    const lm::QualityReport q = lm::measure_quality(m.positions, m.normals, p.directions, &mesh);
    check(q.mapped == m.size(), "not all surfels mapped");
    benchmark::DoNotOptimize(q.local_foldovers);
  }
}

void BM_MapAndLookup(benchmark::State& state, const std::string& name) {
  const lm::SurfelModel* found = model(state, name);
  if (found == nullptr) return;
  const lm::SurfelModel& m = *found;
  const lm::Parameterization p = lm::parameterize({m.positions, m.normals});
  lm::TextureSet textures;
  textures.load(0, std::string(SURFELTEX_TEST_DATA_DIR) + "/textures/earth.jpg");
  for (auto _ : state) {
    const lm::SurfelMapping mapping = lm::map_coordinates(p, {});
    const auto footprints = lm::texture_footprints(m.positions, m.radii, mapping);
    const auto colours = lm::lookup_colours(mapping, textures, footprints);
    check(colours.size() == m.size(), "colour count");
  }
}

void BM_Render(benchmark::State& state, const std::string& name) {
  const lm::SurfelModel* found = model(state, name);
  if (found == nullptr) return;
  const lm::SurfelModel& m = *found;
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
  const lm::SurfelModel* found = model(state, name);
  if (found == nullptr) return;
  const lm::SurfelModel& m = *found;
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
