// libsfl read/write throughput on 1,000,000 surfels (position, normal, radius, diffuse
// colour). Reports bytes/s (MB/s) and surfels/s. Run: build/tests/bench/sfl_io_bench
// Argument 0: uncompressed normals + RGB (31-byte records, the ps3d_typical layout);
// argument 1: cubic-32 normals + RGBA (24-byte records, the models-sfl layout).
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "sfl/sfl.h"

namespace {

constexpr std::size_t kSurfels = 1000000;

sfl::Scene make(bool compressed) {
  using sfl::Property;
  sfl::PropertySet props({Property::Position, Property::Normal, Property::Radius, Property::DiffuseColor},
                         compressed ? sfl::NormalCompression::Cubic32 : sfl::NormalCompression::None,
                         compressed ? sfl::ColorModel::Rgba : sfl::ColorModel::Rgb);
  sfl::Scene s = sfl::make_scene(props, kSurfels);
  sfl::Resolution& r = s.sets[0].mutable_default_resolution();
  auto p = r.mutable_positions();
  auto n = r.mutable_normals();
  auto rad = r.mutable_radii();
  auto c = r.mutable_diffuse_colors();
  for (std::size_t i = 0; i < kSurfels; ++i) {
    float t = static_cast<float>(i) * 0.001f;
    p[i] = {std::cos(t), std::sin(t), t};
    n[i] = {std::cos(t), std::sin(t), 0};
    rad[i] = 0.01f;
    c[i] = {static_cast<std::uint8_t>(i), 128, 255, 255};
  }
  return s;
}

const sfl::Scene& scene(bool compressed) {
  static const sfl::Scene a = make(false), b = make(true);
  return compressed ? b : a;
}

const std::vector<std::uint8_t>& bytes(bool compressed) {
  static const std::vector<std::uint8_t> a = sfl::write_memory(scene(false)),
                                         b = sfl::write_memory(scene(true));
  return compressed ? b : a;
}

std::filesystem::path file(bool compressed) {
  auto p = std::filesystem::temp_directory_path() /
           ("sfl_io_bench_" + std::to_string(::getpid()) + (compressed ? "_c32.sfl" : "_raw.sfl"));
  if (!std::filesystem::exists(p)) {
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes(compressed).data()),
            static_cast<std::streamsize>(bytes(compressed).size()));
  }
  return p;
}

void report(benchmark::State& state, std::size_t size) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * size));
  state.counters["surfels/s"] = benchmark::Counter(static_cast<double>(state.iterations() * kSurfels),
                                                   benchmark::Counter::kIsRate);
  state.counters["MB/s"] = benchmark::Counter(static_cast<double>(state.iterations() * size) / 1e6,
                                              benchmark::Counter::kIsRate);
}

void BM_ReadMemory(benchmark::State& state) {
  const auto& b = bytes(state.range(0) != 0);
  for (auto _ : state) {
    sfl::Scene s = sfl::read_memory(b);
    benchmark::DoNotOptimize(s.sets[0].default_resolution().positions().data());
  }
  report(state, b.size());
}

void BM_ReadFile(benchmark::State& state) {  // from the page cache
  auto p = file(state.range(0) != 0);
  for (auto _ : state) {
    sfl::Scene s = sfl::read_file(p);
    benchmark::DoNotOptimize(s.sets[0].default_resolution().positions().data());
  }
  report(state, bytes(state.range(0) != 0).size());
}

void BM_StreamRead(benchmark::State& state) {  // chunks of 65536 surfels through pread
  auto p = file(state.range(0) != 0);
  for (auto _ : state) {
    sfl::StreamReader reader(p);
    sfl::Resolution chunk;
    for (std::size_t first = 0; first < kSurfels; first += 65536) reader.read(0, 0, first, 65536, chunk);
    benchmark::DoNotOptimize(chunk.positions().data());
  }
  report(state, bytes(state.range(0) != 0).size());
}

void BM_WriteMemory(benchmark::State& state) {
  const sfl::Scene& s = scene(state.range(0) != 0);
  for (auto _ : state) {
    auto b = sfl::write_memory(s);
    benchmark::DoNotOptimize(b.data());
  }
  report(state, bytes(state.range(0) != 0).size());
}

void BM_WriteFile(benchmark::State& state) {  // temporary file + rename, into the page cache
  const sfl::Scene& s = scene(state.range(0) != 0);
  auto p = std::filesystem::temp_directory_path() / ("sfl_io_bench_out_" + std::to_string(::getpid()) + ".sfl");
  for (auto _ : state) sfl::write_file(p, s);
  std::filesystem::remove(p);
  report(state, bytes(state.range(0) != 0).size());
}

BENCHMARK(BM_ReadMemory)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadFile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StreamRead)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WriteMemory)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WriteFile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // Keep freed column and buffer memory in the process between iterations, so the
  // figures measure libsfl's decoding/encoding and not the kernel handing out fresh
  // zeroed pages for every 12 MB column (expensive on virtual machines).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  for (bool c : {false, true}) (void)sfl::read_memory(bytes(c));  // build inputs, warm the heap
  benchmark::RunSpecifiedBenchmarks();
  for (bool c : {false, true}) {
    auto p = std::filesystem::temp_directory_path() /
             ("sfl_io_bench_" + std::to_string(::getpid()) + (c ? "_c32.sfl" : "_raw.sfl"));
    std::filesystem::remove(p);
  }
  benchmark::Shutdown();
  return 0;
}
