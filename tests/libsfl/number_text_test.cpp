// format_g9 against the C library's printf("%.9g"), which wrote the golden dumps:
// special values, every power of two and ten and their neighbours, exact ties of
// nine digits, random floats and doubles, decoded normals.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "sfl/sfl.h"

namespace {

std::string printf_g9(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string ours(double v) {
  char b[sfl::kMaxG9Chars];
  return std::string(b, sfl::format_g9(b, v));
}

/// Compares one value; reports the first few differences only.
class Checker {
 public:
  void operator()(double v) {
    ++checked_;
    std::string expected = printf_g9(v), got = ours(v);
    if (expected != got && ++failures_ <= 10)
      ADD_FAILURE() << std::hexfloat << v << ": printf \"" << expected << "\", format_g9 \"" << got
                    << "\"";
  }
  ~Checker() { EXPECT_EQ(failures_, 0) << "of " << checked_ << " values"; }

 private:
  long checked_ = 0, failures_ = 0;
};

TEST(NumberText, SpecialValuesAsTheDumpPrintsThem) {
  EXPECT_EQ(ours(0.0), "0");
  EXPECT_EQ(ours(-0.0), "-0");
  EXPECT_EQ(ours(INFINITY), "inf");
  EXPECT_EQ(ours(-INFINITY), "-inf");
  EXPECT_EQ(ours(std::numeric_limits<double>::quiet_NaN()), printf_g9(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(ours(-std::numeric_limits<double>::quiet_NaN()), printf_g9(-std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(ours(0.1f), "0.100000001");
  EXPECT_EQ(ours(1e10f), "1e+10");
  EXPECT_EQ(ours(1e-5f), "9.99999975e-06");
  EXPECT_EQ(ours(123456789.0), "123456789");
  EXPECT_EQ(ours(1234567890.0), "1.23456789e+09");
  EXPECT_EQ(ours(0.0001), "0.0001");
  EXPECT_EQ(ours(-1.5), "-1.5");
  EXPECT_EQ(ours(std::numeric_limits<double>::denorm_min()), "4.94065646e-324");
  EXPECT_EQ(ours(std::numeric_limits<double>::max()), "1.79769313e+308");
}

TEST(NumberText, PowersOfTwoAndTenAndTheirNeighbours) {
  Checker check;
  for (int b = -1075; b <= 1024; ++b) {
    const double v = std::ldexp(1.0, b);
    for (double x : {v, std::nextafter(v, 0.0), std::nextafter(v, INFINITY)}) {
      check(x);
      check(-x);
      check(static_cast<float>(x));
    }
  }
  for (int k = -325; k <= 309; ++k) {
    const double v = std::pow(10.0, k);
    const float f = static_cast<float>(v);
    for (double x : {v, std::nextafter(v, 0.0), std::nextafter(v, INFINITY),
                     static_cast<double>(f), static_cast<double>(std::nextafter(f, 0.0f)),
                     static_cast<double>(std::nextafter(f, INFINITY))})
      check(x);
    // Just below a power of ten, rounding to nine digits carries into a new digit.
    check(v * (1 - 4e-10));
  }
}

TEST(NumberText, ExactTiesRoundToEven) {
  // m / 8 with an odd m >= 8e6 is exactly x.xxx...125 etc.: ten significant digits
  // ending in 5, a tie at nine digits.
  Checker check;
  for (std::uint32_t m = 8000001; m < (1u << 24); m += 2 * 97) {
    check(static_cast<float>(m) / 8.0f);
    check(static_cast<float>(m) / 16.0f);
  }
  EXPECT_EQ(ours(1000000.125f), "1000000.12");
  EXPECT_EQ(ours(1000000.375f), "1000000.38");
}

TEST(NumberText, RandomFloatsAndDoubles) {
  Checker check;
  std::mt19937_64 rng(20240611);
  for (int i = 0; i < 400000; ++i) check(std::bit_cast<float>(static_cast<std::uint32_t>(rng())));
  for (int i = 0; i < 150000; ++i) check(std::bit_cast<double>(rng()));
  // Typical coordinates: small magnitudes with all 24 bits used.
  std::uniform_real_distribution<float> coord(-2.0f, 2.0f);
  for (int i = 0; i < 200000; ++i) check(coord(rng));
}

TEST(NumberText, DecodedNormals) {
  // The dump prints cubic-32 normals decoded in double precision.
  Checker check;
  std::mt19937 rng(7);
  for (int i = 0; i < 100000; ++i) {
    auto code = static_cast<std::uint32_t>(rng()) & 0xDFFFFFFFu;  // faces 0-5 and 6 (zero)
    auto n = sfl::decode_normal(sfl::NormalCompression::Cubic32, code);
    if (!n) continue;
    for (double c : *n) check(c);
  }
}

TEST(NumberText, AppendsAndNeverWritesPastTheLongestText) {
  std::string s = "x=";
  sfl::append_g9(s, -1.23456789e-308);
  EXPECT_EQ(s, "x=-1.23456789e-308");
  char b[sfl::kMaxG9Chars + 8];
  std::fill(std::begin(b), std::end(b), '#');
  for (double v : {-1.23456789e-308, -0.000123456789, -123456789.0, -1.5e300}) {
    char* end = sfl::format_g9(b, v);
    EXPECT_LE(end - b, 16);
    EXPECT_TRUE(std::all_of(b + sfl::kMaxG9Chars, std::end(b), [](char c) { return c == '#'; }));
  }
}

}  // namespace
