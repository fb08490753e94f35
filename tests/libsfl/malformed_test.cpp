// Malformed input: every truncation, bad magic, absurd counts and offsets, cycles,
// overlaps, short records, random corruption. Each gives sfl::Error, never a crash
// (CI runs this under ASan + UBSan), and the tolerant dump never throws.
#include <gtest/gtest.h>

#include <random>

#include "sfl/sfl.h"
#include "test_util.h"

namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes golden(const char* name) { return sfl_test::read_bytes(sfl_test::test_data() / "sfl" / name); }

using sfl_test::put32;

/// Expects read_memory to fail with a message naming the buffer, a byte offset and `what`.
void expect_error(const Bytes& b, const std::string& what) {
  try {
    sfl::read_memory(b, "bad.sfl");
    ADD_FAILURE() << "no error, expected: " << what;
  } catch (const sfl::Error& e) {
    std::string msg = e.what();
    EXPECT_EQ(msg.rfind("bad.sfl: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_NE(e.offset(), sfl::Error::kNoOffset) << msg;
    EXPECT_NE(msg.find("(byte "), std::string::npos) << msg;
  }
  std::string d = sfl::dump_bytes(b);  // must not throw or crash
  EXPECT_EQ(d.rfind("SFLDUMP 1 mode=raw\n", 0), 0u);
}

TEST(Malformed, EveryTruncationOfGoldenFilesFails) {
  for (const char* name : {"minimal_positions.sfl", "multi_set.sfl", "multi_resolution.sfl",
                           "ps3d_typical.sfl"}) {
    Bytes full = golden(name);
    for (std::size_t n = 0; n < full.size(); ++n) {
      Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
      EXPECT_THROW(sfl::read_memory(cut), sfl::Error) << name << " cut at " << n;
      std::string d = sfl::dump_bytes(cut);
      EXPECT_EQ(d.rfind("SFLDUMP 1 mode=raw\n", 0), 0u);
    }
  }
}

TEST(Malformed, TruncatedRecordsShowTheOriginalErrorLinesInTheDump) {
  Bytes b = golden("minimal_positions.sfl");
  b.resize(0xE0 + 12 + 5);  // one whole record and a bit of the second
  std::string d = sfl::dump_bytes(b);
  EXPECT_NE(d.find("  resolution 0: num_surfels 3\n    s 0 pos 0 0 0\n"
                   "    ERROR: beginSurfel failed at surfel 1\n"),
            std::string::npos)
      << d;
  Bytes head = golden("minimal_positions.sfl");
  head.resize(0x30);
  EXPECT_EQ(sfl::dump_bytes(head), "SFLDUMP 1 mode=raw\nERROR: InStream::open failed\n");
}

TEST(Malformed, UnreachableSetsAndResolutionsShowOneErrorLineEach) {
  Bytes b = golden("minimal_positions.sfl");
  put32(b, 0x40, 3);  // NUM_SURFEL_SETS 3, but the list has one child
  std::string d = sfl::dump_bytes(b);
  EXPECT_NE(d.find("num_surfel_sets: 3\n"), std::string::npos) << d;
  EXPECT_NE(d.find("    s 2 pos -1.5 0.25 1e+10\nsurfel_set 1\n  ERROR: seekSurfelSet failed\n"
                   "surfel_set 2\n  ERROR: seekSurfelSet failed\nEND\n"),
            std::string::npos)
      << d;
  b = golden("minimal_positions.sfl");
  put32(b, 0x64, 3);  // NUM_RESOLUTIONS 3, but the set has one child
  d = sfl::dump_bytes(b);
  EXPECT_NE(d.find("  num_resolutions: 3\n  res0_index: 2 (default)\n  resolution 0: num_surfels 3\n"),
            std::string::npos)
      << d;
  EXPECT_NE(d.find("  resolution 1: ERROR: seekResolution failed\n"
                   "  resolution 2: ERROR: seekResolution failed\nEND\n"),
            std::string::npos)
      << d;
}

TEST(Malformed, BadMagicAndVersions) {
  Bytes b = golden("minimal_positions.sfl");
  b[0] = 'X';
  expect_error(b, "GFLF");
  b = golden("minimal_positions.sfl");
  b[9] = 'X';
  expect_error(b, "SFLF");
  b = golden("minimal_positions.sfl");
  put32(b, 4, 0x00000100);
  expect_error(b, "GFF version");
  b = golden("minimal_positions.sfl");
  put32(b, 4, 0x00010000);  // only bits 8-15 are checked by the original reader
  EXPECT_NO_THROW(sfl::read_memory(b));
}

// Offsets below refer to the annotated hex dump of minimal_positions.sfl (format doc, section 7).
TEST(Malformed, AbsurdOffsetsAndCounts) {
  Bytes b = golden("minimal_positions.sfl");
  put32(b, 0x10, 0xFFFFFFF0);  // root directory offset
  expect_error(b, "directory entry");
  b = golden("minimal_positions.sfl");
  put32(b, 0xC4, 0xFFFFFFFF);  // NUM_SURFELS: 4 billion records
  expect_error(b, "SURFEL_RSL_DATA holds 36 bytes");
  b = golden("minimal_positions.sfl");
  put32(b, 0xCC, 0xFFFFFFF0);  // DATA byte count beyond the file
  put32(b, 0xC4, 0x15555550);
  expect_error(b, "extend past the end");
  b = golden("minimal_positions.sfl");
  put32(b, 0xD0, 0xFFFFFF00);  // DATA offset beyond the file
  expect_error(b, "extend past the end");
  b = golden("minimal_positions.sfl");
  put32(b, 0xAC, 5000);  // NUM_CHILDREN of the set
  expect_error(b, "exceeds the 1024 child slots");
  b = golden("minimal_positions.sfl");
  put32(b, 0x40, 70000);  // NUM_SURFEL_SETS far beyond the children
  expect_error(b, "out of bounds");
  b = golden("minimal_positions.sfl");
  put32(b, 0x64, 7);  // NUM_RESOLUTIONS beyond the children
  expect_error(b, "out of bounds");
  b = golden("minimal_positions.sfl");
  put32(b, 0x90, 0x00000000);  // PROP_INDICES/OFFSETS disagree: indices count 0
  expect_error(b, "PROP_INDICES and PROP_OFFSETS");
}

TEST(Malformed, SurfelSizeSmallerThanItsProperties) {
  Bytes b = golden("minimal_positions.sfl");
  put32(b, 0x7C, 8);
  expect_error(b, "smaller than its properties");
  b = golden("minimal_positions.sfl");
  put32(b, 0x7C, 0);
  expect_error(b, "smaller than its properties");
}

TEST(Malformed, CyclicAndOverlappingReferences) {
  Bytes b = golden("minimal_positions.sfl");
  put32(b, 0x64, 2);      // two resolutions ...
  put32(b, 0xAC, 3);      // ... and child slots for them,
  put32(b, 0xDC, 0xBC);   // but the first one's LINK points at itself
  expect_error(b, "reached twice");
  b = golden("minimal_positions.sfl");
  put32(b, 0x58, 0x14);  // the set list's first child is the root directory
  expect_error(b, "reached twice");
  b = golden("minimal_positions.sfl");
  put32(b, 0x34, 0x14);  // the root's first child is the root itself
  expect_error(b, "reached twice");
  // Two resolutions sharing one block of records.
  Bytes m = golden("multi_resolution.sfl");
  sfl::Scene s = sfl::read_memory(m);
  ASSERT_EQ(s.sets[0].resolutions().size(), 3u);
  // Find the DATA entries (tag 0x0171, type LDB) and point the third at the second's records.
  std::vector<std::size_t> data_entries;
  for (std::size_t i = 0; i + 12 <= m.size(); i += 4)
    if (m[i] == 0x01 && m[i + 1] == 0x71 && m[i + 2] == 0x00 && m[i + 3] == 0x0A) data_entries.push_back(i);
  ASSERT_EQ(data_entries.size(), 3u);
  std::copy(m.begin() + static_cast<std::ptrdiff_t>(data_entries[1] + 8),
            m.begin() + static_cast<std::ptrdiff_t>(data_entries[1] + 12),
            m.begin() + static_cast<std::ptrdiff_t>(data_entries[2] + 8));
  expect_error(m, "overlap");
}

TEST(Malformed, MissingMandatoryFields) {
  Bytes b = golden("minimal_positions.sfl");
  b[0x74] = 0x7F;  // SURFEL_SIZE becomes an unknown tag
  expect_error(b, "SURFEL_SET_SURFEL_SIZE");
  b = golden("minimal_positions.sfl");
  b[0x80] = 0x7F;  // PROPERTIES becomes an unknown tag
  expect_error(b, "SURFEL_SET_PROPERTIES");
  b = golden("minimal_positions.sfl");
  b[0xA4] = 0x7F;  // NUM_CHILDREN of the set disappears before DOWNLINK
  expect_error(b, "NUM_CHILDREN");
  b = golden("minimal_positions.sfl");
  b[0x68] = 0x01;  // FORMAT_VERSION tag is fine, but make its value have upper bits
  put32(b, 0x70, 0x00010001);
  expect_error(b, "format version");
}

TEST(Malformed, PropertyMaskDisagreeingWithTheLayoutTrustsTheOffsets) {
  // The original writers sometimes set a property bit without listing it: the reader
  // treats the property as not stored and decodes what the offsets describe.
  Bytes b = golden("minimal_positions.sfl");
  put32(b, 0x88, 0x00000011);  // POSITION | RADIUS, but PROP_INDICES lists POSITION only
  sfl::Scene s = sfl::read_memory(b);
  const auto& r = s.sets[0].default_resolution();
  EXPECT_TRUE(s.sets[0].properties().has(sfl::Property::Radius));
  EXPECT_FALSE(r.has(sfl::Property::Radius));
  EXPECT_EQ(r.positions()[1], (sfl::Vec3f{1, 2, 3}));
  EXPECT_TRUE(sfl::write_memory(s) == b);  // and it survives a rewrite byte for byte
}

TEST(Malformed, RandomCorruptionNeverCrashes) {
  std::mt19937 rng(12345);
  for (const char* name : {"multi_set.sfl", "ps3d_typical.sfl", "multi_resolution.sfl"}) {
    const Bytes full = golden(name);
    for (int iter = 0; iter < 1500; ++iter) {
      Bytes b = full;
      int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        std::size_t at = rng() % b.size();
        switch (rng() % 3) {
          case 0: b[at] = static_cast<std::uint8_t>(rng()); break;
          case 1: b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;
          default: {
            std::size_t w = at & ~std::size_t{3};
            if (w + 4 <= b.size()) put32(b, w, rng() % 2 ? rng() : static_cast<std::uint32_t>(rng() % 2048));
          }
        }
      }
      try {
        sfl::Scene s = sfl::read_memory(b);
        // What reads must also write and read back to the same scene.
        sfl::Scene again = sfl::read_memory(sfl::write_memory(s));
        EXPECT_EQ(sfl::dump(again), sfl::dump(s));
      } catch (const sfl::Error&) {
      }
      (void)sfl::dump_bytes(b);
    }
  }
}

}  // namespace
