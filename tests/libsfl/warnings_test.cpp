// Malformations the original library reads without a word, as libsfl does, but with a
// warning: an identifier without its terminating NUL, NUM_SURFEL_SETS stored as FLOAT,
// an entry with an unknown type code (and a known field stored twice).
#include <gtest/gtest.h>

#include "sfl/sfl.h"
#include "test_util.h"

namespace {

using Bytes = std::vector<std::uint8_t>;
using sfl_test::put16;
using sfl_test::put32;

std::size_t find_entry(const Bytes& b, std::uint16_t tag, std::uint16_t type) {
  std::size_t at = sfl_test::find_entry(b, tag, type);
  EXPECT_NE(at, std::string::npos) << "no single entry of tag " << tag;
  return at == std::string::npos ? 0 : at;
}

/// A small file with a title and a named set, as libsfl writes it.
Bytes sample() {
  sfl::Scene s = sfl::make_scene({sfl::Property::Position}, 2);
  s.header.title = "sample";
  s.sets[0].identifier = "points cloud";  // 13 bytes with the NUL: out of line
  return sfl::write_memory(s);
}

struct Read {
  sfl::Scene scene;
  std::vector<sfl::Warning> warnings;
};

Read read_with_warnings(const Bytes& b) {
  Read r;
  sfl::ReadOptions options{[&](const sfl::Warning& w) { r.warnings.push_back(w); }};
  r.scene = sfl::read_memory(b, "odd.sfl", options);
  return r;
}

TEST(Warnings, TheGoldenFilesHaveNone) {
  for (const auto& f : sfl_test::golden_files()) {
    std::vector<sfl::Warning> warnings;
    sfl::read_file(f, {[&](const sfl::Warning& w) { warnings.push_back(w); }});
    EXPECT_TRUE(warnings.empty()) << f << ": " << warnings.front().text();
  }
}

TEST(Warnings, AnIdentifierWithoutItsNulReadsAsTheDefaultAndWarns) {
  Bytes b = sample();
  const std::size_t entry = find_entry(b, 0x0162, 8);
  put32(b, entry + 4, 12);  // count without the NUL: the 12 characters only
  Read r = read_with_warnings(b);
  ASSERT_EQ(r.warnings.size(), 1u);
  const sfl::Warning& w = r.warnings[0];
  EXPECT_EQ(w.file, "odd.sfl");
  EXPECT_EQ(w.offset, entry);
  EXPECT_EQ(w.message,
            "surfel set 0: SURFEL_SET_IDENTIFIER (tag 0x0162) is stored as 12 ASCII without a "
            "terminating NUL, expected ASCII ending in NUL; ignored as the original library does; "
            "the set has the default identifier surfelSetNN");
  EXPECT_EQ(w.text(), "odd.sfl: " + w.message + " (byte " + std::to_string(entry) + ")");
  EXPECT_FALSE(r.scene.sets.at(0).identifier);
  EXPECT_EQ(r.scene.sets[0].identifier_or_default(0), "surfelSet00");
  EXPECT_EQ(r.scene.sets[0].default_resolution().size(), 2u);
  // Kept as an unknown entry: it survives a rewrite.
  EXPECT_TRUE(sfl::read_memory(sfl::write_memory(r.scene)) == r.scene);
}

TEST(Warnings, NumSurfelSetsStoredAsFloatReadsAsNoSetsAndWarns) {
  Bytes b = sample();
  const std::size_t entry = find_entry(b, 0x0130, 4);
  put16(b, entry + 2, 6);  // FLOAT
  Read r = read_with_warnings(b);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].offset, entry);
  EXPECT_NE(r.warnings[0].message.find("surfel-set list: NUM_SURFEL_SETS (tag 0x0130) is stored as 1 "
                                       "FLOAT, expected one UINT32"),
            std::string::npos)
      << r.warnings[0].message;
  EXPECT_NE(r.warnings[0].message.find("the file reads as 0 surfel sets"), std::string::npos);
  EXPECT_TRUE(r.scene.sets.empty());
  // The streaming reader and the file reader warn alike.
  std::vector<sfl::Warning> streamed;
  sfl::StreamReader reader(b, "odd.sfl", {[&](const sfl::Warning& w) { streamed.push_back(w); }});
  ASSERT_EQ(streamed.size(), 1u);
  EXPECT_EQ(streamed[0].text(), r.warnings[0].text());
}

TEST(Warnings, AnUnknownTypeCodeIsKeptAndWarns) {
  Bytes b = sample();
  const std::size_t entry = find_entry(b, 0x0100, 8);  // TITLE
  put16(b, entry + 2, 99);
  Read r = read_with_warnings(b);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].offset, entry + 2);
  EXPECT_EQ(r.warnings[0].message,
            "main header: TITLE (tag 0x0100) has the unknown type code 99 (valid are 0..12); its 4 "
            "value bytes are kept unread");
  EXPECT_FALSE(r.scene.header.title);
  EXPECT_EQ(r.scene.sets.size(), 1u);
  EXPECT_TRUE(sfl::read_memory(sfl::write_memory(r.scene)) == r.scene);
}

TEST(Warnings, AKnownFieldStoredTwiceUsesTheFirst) {
  Bytes b = sample();
  // The set's PROP_OFFSETS entry (after SURFEL_SIZE) becomes a second SURFEL_SIZE.
  const std::size_t offsets = find_entry(b, 0x0154, 4);
  put16(b, offsets, 0x0151);
  put16(b, find_entry(b, 0x0153, 2), 0x0999);  // and PROP_INDICES an unknown tag
  Read r = read_with_warnings(b);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].offset, offsets);
  EXPECT_NE(r.warnings[0].message.find("SURFEL_SET_SURFEL_SIZE (tag 0x0151) occurs again in the "
                                       "directory; the first one is used"),
            std::string::npos)
      << r.warnings[0].message;
  EXPECT_EQ(r.scene.sets.at(0).stored_layout()->surfel_size, 12u);
}

TEST(Warnings, WithoutAHandlerTheyPassSilently) {
  Bytes b = sample();
  put16(b, find_entry(b, 0x0130, 4) + 2, 6);
  EXPECT_TRUE(sfl::read_memory(b, "odd.sfl").sets.empty());
}

}  // namespace
