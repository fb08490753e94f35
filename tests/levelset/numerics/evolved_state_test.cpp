// Evolved state file: round trips (memory, file), resuming, malformed input, text export.
#include "levelset/numerics/evolved_state.h"
#include "levelset/base/error.h"

#include "support/xyzn_test_io.h"

#include <unistd.h>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace levelset::numerics {
namespace {

EvolveOptions small_options(std::int64_t steps) {
  EvolveOptions o;
  o.grid.voxel_size = 0.15;
  o.stop = StopCriterion::Steps;
  o.stop_steps = steps;
  return o;
}

const EvolveResult& small_result() {
  static const EvolveResult r = [] {
    const auto s = testing::fibonacci_sphere(300, 1.0);
    return evolve_surfels(s.positions, s.normals, s.radii, small_options(3));
  }();
  return r;
}

void expect_same_level_set(const LevelSet& a, const LevelSet& b) {
  const GridGeometry& g = a.geometry();
  ASSERT_EQ(g.dims, b.geometry().dims);
  EXPECT_EQ(g.origin, b.geometry().origin);
  EXPECT_EQ(g.spacing, b.geometry().spacing);
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) ASSERT_EQ(a.value({i, j, k}), b.value({i, j, k}));
}

void expect_same_surfels(const std::vector<TrackedSurfel>& a, const std::vector<TrackedSurfel>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].original, b[i].original);
    EXPECT_EQ(a[i].position, b[i].position);
    EXPECT_EQ(a[i].normal, b[i].normal);
    EXPECT_EQ(a[i].cell, b[i].cell);
  }
}

TEST(EvolvedState, MemoryRoundTripIsExact) {
  const EvolveResult& r = small_result();
  const EvolvedState state = state_from_result(r, 0x1234abcdull);
  const auto bytes = write_state_memory(state);
  // layout: header, level set, 84 bytes per surfel
  EXPECT_EQ(std::memcmp(bytes.data(), "SLTXEVST", 8), 0);
  std::uint64_t ls_size = 0;
  for (int i = 0; i < 8; ++i) ls_size |= std::uint64_t(bytes[48 + i]) << (8 * i);
  EXPECT_EQ(bytes.size(), 56 + ls_size + 84 * r.surfels.size());
  const EvolvedState back = read_state_memory(bytes);
  EXPECT_EQ(back.steps, 3);
  EXPECT_EQ(back.time, r.stats.time);
  EXPECT_EQ(back.input_fingerprint, 0x1234abcdull);
  expect_same_surfels(back.surfels, r.surfels);
  ASSERT_TRUE(back.level_set.has_value());
  expect_same_level_set(*back.level_set, *r.level_set);
}

TEST(EvolvedState, FileRoundTripThroughTemporary) {
  const EvolveResult& r = small_result();
  const auto dir = std::filesystem::temp_directory_path() / ("surfeltex_evolved_state_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "state.bin";
  { std::ofstream(path) << "old contents"; } // overwritten by the rename
  save_state(path, state_from_result(r, 7));
  EXPECT_FALSE(std::filesystem::exists(dir / "state.bin.tmp"));
  const EvolvedState back = load_state(path);
  EXPECT_EQ(back.input_fingerprint, 7u);
  expect_same_surfels(back.surfels, r.surfels);
  EXPECT_THROW((void)load_state(dir / "missing.bin"), levelset::Error);
  std::filesystem::remove_all(dir);
}

TEST(EvolvedState, ResumingContinuesTheEvolution) {
  const auto s = testing::fibonacci_sphere(300, 1.0);
  const EvolveResult direct = evolve_surfels(s.positions, s.normals, s.radii, small_options(6));
  const EvolvedState saved = read_state_memory(write_state_memory(state_from_result(small_result(), 0)));
  const EvolveResult resumed =
      continue_evolution(*saved.level_set, saved.surfels, saved.steps, saved.time, small_options(6));
  EXPECT_EQ(resumed.stats.steps, 6);
  EXPECT_NEAR(resumed.stats.time, direct.stats.time, 1e-12);
  const double h = direct.level_set->geometry().spacing;
  ASSERT_EQ(resumed.positions.size(), direct.positions.size());
  for (std::size_t i = 0; i < direct.positions.size(); ++i)
    EXPECT_LT(glm::length(resumed.positions[i] - direct.positions[i]), 0.05 * h);
  // nothing left to do: a resumed run that is already there takes no step
  const EvolveResult idle =
      continue_evolution(*saved.level_set, saved.surfels, saved.steps, saved.time, small_options(3));
  EXPECT_EQ(idle.stats.steps, 3);
  expect_same_surfels(idle.surfels, saved.surfels);
}

TEST(EvolvedState, FingerprintIdentifiesTheInput) {
  auto s = testing::fibonacci_sphere(50, 1.0);
  const std::uint64_t a = input_fingerprint(s.positions);
  EXPECT_EQ(a, input_fingerprint(s.positions));
  s.positions[17].y = std::nextafter(s.positions[17].y, 2.0);
  EXPECT_NE(a, input_fingerprint(s.positions));
  EXPECT_NE(input_fingerprint({}), a);
}

// Malformed files: each case names what it breaks. All must fail with StateFormatError,
// never crash or allocate what the header claims.
TEST(EvolvedState, MalformedInputIsRejected) {
  const auto good = write_state_memory(state_from_result(small_result(), 0));
  const auto expect_bad = [](std::vector<std::uint8_t> bytes, const char* what) {
    EXPECT_THROW((void)read_state_memory(bytes), StateFormatError) << what;
  };
  const auto set_u64 = [](std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
  };
  expect_bad({}, "empty");
  expect_bad(std::vector<std::uint8_t>(good.begin(), good.begin() + 40), "truncated header");
  for (std::size_t cut : {std::size_t(57), good.size() / 2, good.size() - 84, good.size() - 1})
    expect_bad(std::vector<std::uint8_t>(good.begin(), good.begin() + std::ptrdiff_t(cut)), "truncated body");
  auto b = good;
  b[0] = 'X';
  expect_bad(b, "bad magic");
  b = good;
  b[8] = 2;
  expect_bad(b, "unknown version");
  b = good;
  set_u64(b, 16, std::uint64_t(1) << 60);
  expect_bad(b, "huge surfel count (must not allocate)");
  b = good;
  set_u64(b, 16, small_result().surfels.size() + 1);
  expect_bad(b, "surfel count one too many");
  b = good;
  set_u64(b, 48, ~std::uint64_t(0));
  expect_bad(b, "level-set length beyond the file");
  b = good;
  b[56] = 'Z';
  expect_bad(b, "level-set section with a bad magic");
  b = good;
  b.push_back(0);
  expect_bad(b, "trailing byte");
  b = good;
  set_u64(b, 32, 0xfff8000000000000ull); // NaN time
  expect_bad(b, "NaN time");
  b = good;
  set_u64(b, b.size() - 84, 0x7ff0000000000000ull); // +inf in the last record
  expect_bad(b, "infinite position");
}

TEST(EvolvedState, TrackedPointsAsText) {
  const EvolveResult& r = small_result();
  std::ostringstream out;
  write_tracked_text(out, r.surfels, r.curvatures);
  std::istringstream in(out.str());
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "# index x y z nx ny nz x0 y0 z0 curvature");
  std::size_t lines = 0, index = 0;
  double x, y, z, nx, ny, nz, x0, y0, z0, k;
  while (in >> index >> x >> y >> z >> nx >> ny >> nz >> x0 >> y0 >> z0 >> k) {
    EXPECT_EQ(index, lines);
    EXPECT_NEAR(x, r.positions[lines].x, 1e-8);
    EXPECT_NEAR(k, r.curvatures[lines], 1e-6 * std::abs(r.curvatures[lines]) + 1e-9);
    ++lines;
  }
  EXPECT_EQ(lines, r.surfels.size());
}

} // namespace
} // namespace levelset::numerics
