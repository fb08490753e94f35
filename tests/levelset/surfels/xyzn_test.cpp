// The xyzn reader and writer: column rules, errors with file and line, colours, round trip.
#include "levelset/surfels/xyzn.h"

#include "levelset/base/error.h"
#include "support/test_models.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <sstream>

using namespace levelset;
using namespace levelset::surfels;

namespace {

SurfelCloud parse(const std::string& text) {
  std::istringstream in(text);
  return parse_xyzn(in, "t.xyzn");
}

void expect_error(const std::string& text, std::size_t line, const std::string& what) {
  try {
    (void)parse(text);
    FAIL() << "accepted: " << text;
  } catch (const levelset::Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.context().file, "t.xyzn");
    if (line > 0) {
      EXPECT_EQ(e.context().line, line) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

} // namespace

TEST(Xyzn, ColumnsCommentsAndRadii) {
  const SurfelCloud six = parse("# two surfels\n0 0 0 0 0 2\n\n1 0 0 0 3 0\n");
  ASSERT_EQ(six.size(), 2u);
  EXPECT_EQ(six.normals[0], Vec3(0, 0, 1)); // normalised
  EXPECT_EQ(six.normals[1], Vec3(0, 1, 0));
  EXPECT_NEAR(six.radii[0], 0.8, 1e-12); // estimated: 0.8 x the distance to the neighbour
  EXPECT_TRUE(six.colours.empty());
  const SurfelCloud ten = parse("0 0 0 0 0 1 0.5 255 0 51\n1 0 0 0 0 1 0.25 0 255 0\n");
  EXPECT_EQ(ten.radii[1], 0.25);
  ASSERT_EQ(ten.colours.size(), 2u);
  EXPECT_EQ(ten.colours[0], Vec3(1.0, 0.0, 0.2));
}

TEST(Xyzn, MalformedLinesNameTheFileAndLine) {
  expect_error("0 0 0 0 0 1 0.1\n1 2 3\n", 2, "expected 6, 7 or 10 columns");
  expect_error("0 0 0 0 0 1 0.1\n0 0 0 0 0 1\n", 2, "like the first line");
  expect_error("0 0 0 0 0 0\n", 1, "zero normal");
  expect_error("0 0 x 0 0 1\n", 1, "not a number");
  expect_error("0 0 0 0 0 1 -1\n", 1, "negative radius");
  expect_error("0 0 0 0 0 1 1 0 0 300\n", 1, "colour outside 0..255");
  expect_error("0 0 0 0 0 1 inf\n", 1, "not a number");
  expect_error("# nothing\n", 0, "no surfels");
  EXPECT_THROW((void)read_xyzn("/nonexistent/model.xyzn"), levelset::Error);
}

TEST(Xyzn, WriteThenReadGivesTheCloudBack) {
  SurfelCloud spot = read_xyzn(mapping_test::test_model("spot.xyzn"));
  EXPECT_EQ(spot.colours.size(), spot.size()); // the 10-column model has colours
  const auto path = std::filesystem::temp_directory_path() / ("surfeltex_xyzn_round_trip_" + std::to_string(::getpid()) + ".xyzn");
  write_xyzn(spot, path);
  const SurfelCloud back = read_xyzn(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), spot.size());
  for (std::size_t i = 0; i < spot.size(); ++i) {
    EXPECT_LT(glm::length(back.positions[i] - spot.positions[i]), 1e-6);
    EXPECT_NEAR(back.radii[i], spot.radii[i], 1e-8);
    EXPECT_LT(glm::length(back.colours[i] - spot.colours[i]), 1e-9); // 8-bit colours survive exactly
  }
}
