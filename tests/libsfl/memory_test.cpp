// Memory: no count in a file makes the reader allocate more than the file can back,
// and running out of memory is an sfl::Error naming the file. The global operator
// new of this test program records the largest request and can refuse large ones.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "sfl/sfl.h"
#include "test_util.h"

namespace {
std::atomic<std::size_t> g_largest{0};
std::atomic<std::size_t> g_refuse_above{~std::size_t{0}};
}  // namespace

void* operator new(std::size_t n) {
  if (n > g_refuse_above.load(std::memory_order_relaxed)) throw std::bad_alloc();
  std::size_t seen = g_largest.load(std::memory_order_relaxed);
  while (n > seen && !g_largest.compare_exchange_weak(seen, n)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
// The replacement new above takes its memory from malloc; GCC does not see that.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

using Bytes = std::vector<std::uint8_t>;

/// The largest single allocation made by `f`.
template <class F>
std::size_t largest_allocation(F&& f) {
  g_largest = 0;
  f();
  return g_largest.load();
}

/// A small file with every kind of count: strings, markers, feature relations,
/// property words, offsets, resolutions, surfels.
Bytes sample() {
  using sfl::Property;
  sfl::Scene s = sfl::make_scene(sfl::PropertySet({Property::Position, Property::Normal,
                                                   Property::DiffuseColor},
                                                  sfl::NormalCompression::Cubic16,
                                                  sfl::ColorModel::Rgb),
                                 3);
  s.header.title = "count bombs";
  s.header.description = "every count of this file is set to huge values in turn";
  s.sets[0].identifier = "set";
  s.sets[0].markers = {{0, 0.5f, 0.5f}, {2, 0.25f, 0.75f}};
  s.sets[0].feature_relations = {{0, 1}};
  s.sets[0].add_resolution(2);
  return sfl::write_memory(s);
}

TEST(Memory, NoCountMakesTheReaderAllocateBeyondTheFile) {
  // Every aligned 32-bit word of the file in turn becomes a huge count; whatever the
  // reader then does (fail or read), no allocation exceeds a small bound. The dump's
  // output buffer (64 kB) and its text are the largest legitimate ones.
  const Bytes original = sample();
  const std::size_t read_bound = 64 * 1024, dump_bound = 256 * 1024;
  for (std::size_t off = 0; off + 4 <= original.size(); off += 4) {
    for (std::uint32_t bomb : {0xFFFFFFFFu, 0x7FFFFFFFu, 0x10000000u, 0x00100000u}) {
      Bytes b = original;
      for (int i = 0; i < 4; ++i) b[off + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(bomb >> (24 - 8 * i));
      EXPECT_LE(largest_allocation([&] {
                  try {
                    sfl::read_memory(b, "bomb.sfl");
                  } catch (const sfl::Error&) {
                  }
                }),
                read_bound)
          << "word at byte " << off << " = " << bomb;
      EXPECT_LE(largest_allocation([&] {
                  try {
                    sfl::StreamReader r(b, "bomb.sfl");
                    sfl::Resolution chunk;
                    for (std::size_t s = 0; s < r.structure().sets.size(); ++s)
                      for (std::size_t k = 0; k < r.structure().sets[s].resolutions().size(); ++k)
                        r.read(s, k, 0, ~std::size_t{0}, chunk);
                  } catch (const sfl::Error&) {
                  }
                }),
                read_bound)
          << "word at byte " << off << " = " << bomb;
      EXPECT_LE(largest_allocation([&] { (void)sfl::dump_bytes(b); }), dump_bound)
          << "word at byte " << off << " = " << bomb;
    }
  }
}

TEST(Memory, RunningOutOfMemoryIsAnErrorNamingTheFile) {
  auto dir = sfl_test::temp_dir("memory");
  const auto path = dir / "large.sfl";
  sfl::write_file(path, sfl::make_scene({sfl::Property::Position, sfl::Property::Radius}, 100000));
  auto expect_out_of_memory = [&](auto&& read) {
    g_refuse_above = 256 * 1024;  // the columns need 1.2 MB and 400 kB
    try {
      read();
      ADD_FAILURE() << "no error";
    } catch (const sfl::Error& e) {
      EXPECT_EQ(e.file(), path.string());
      EXPECT_NE(std::string(e.what()).find("out of memory reading the file"), std::string::npos)
          << e.what();
    } catch (const std::bad_alloc&) {
      ADD_FAILURE() << "a bare std::bad_alloc";
    }
    g_refuse_above = ~std::size_t{0};
  };
  expect_out_of_memory([&] { sfl::read_file(path); });
  const Bytes bytes = sfl_test::read_bytes(path);
  expect_out_of_memory([&] { sfl::read_memory(bytes, path.string()); });
  expect_out_of_memory([&] {
    sfl::StreamReader r(path);
    sfl::Resolution all;
    r.read(0, 0, 0, 100000, all);
  });
  expect_out_of_memory([&] { sfl::InputFile(path).read_all(); });
  EXPECT_EQ(sfl::read_file(path).total_surfels(), 100000u);  // and with memory it reads
  std::filesystem::remove_all(dir);
}

}  // namespace
