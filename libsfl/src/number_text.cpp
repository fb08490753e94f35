#include "sfl/number_text.h"

#include <array>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>

namespace sfl {
namespace {

__extension__ typedef unsigned __int128 U128;  // GCC and Clang on 64-bit targets

constexpr int kDigits = 9;               // significant digits of %.9g
constexpr std::uint64_t kLow = 100000000;  // 10^8: smallest 9-digit integer
constexpr std::uint64_t kHigh = 1000000000;

constexpr std::array<U128, 39> make_powers() {
  std::array<U128, 39> p{};
  p[0] = 1;
  for (std::size_t i = 1; i < p.size(); ++i) p[i] = p[i - 1] * 10;
  return p;
}
constexpr std::array<U128, 39> kPow10 = make_powers();

constexpr int bit_length(U128 x) {
  auto hi = static_cast<std::uint64_t>(x >> 64);
  if (hi) return 128 - std::countl_zero(hi);
  return 64 - std::countl_zero(static_cast<std::uint64_t>(x));
}

constexpr std::array<int, 39> make_power_bits() {
  std::array<int, 39> b{};
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = bit_length(kPow10[i]);
  return b;
}
constexpr std::array<int, 39> kPow10Bits = make_power_bits();

/// The eight decimal digits of hi4 * 10^4 + lo4 (each < 10^4) as ASCII, the first in
/// the lowest byte (SIMD within a register: 4 + 4 digits, then 2 + 2, then 1 + 1).
std::uint64_t eight_digits(std::uint32_t hi4, std::uint32_t lo4) {
  std::uint64_t merged = hi4 | (static_cast<std::uint64_t>(lo4) << 32);
  const std::uint64_t div100 = ((merged * 10486) >> 20) & ((0x7Full << 32) | 0x7Full);
  merged -= div100 * 100;
  merged = (merged << 16) | div100;
  const std::uint64_t div10 =
      ((merged * 103) >> 10) & ((0xFull << 48) | (0xFull << 32) | (0xFull << 16) | 0xFull);
  merged -= div10 * 10;
  merged = (merged << 8) | div10;
  return merged + 0x3030303030303030u;
}

constexpr char kPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

/// 10^-32 .. 10^32 as doubles (rounded where inexact): for a first guess of the
/// decimal exponent only.
constexpr std::array<double, 65> make_double_powers() {
  std::array<double, 65> p{};
  p[32] = 1;
  for (int i = 1; i <= 32; ++i) {
    p[static_cast<std::size_t>(32 + i)] = p[static_cast<std::size_t>(31 + i)] * 10;
    p[static_cast<std::size_t>(32 - i)] = 1 / p[static_cast<std::size_t>(32 + i)];
  }
  return p;
}
constexpr std::array<double, 65> kPow10Double = make_double_powers();

/// floor(a / 2^s) for 0 < s < bits of U, and whether the rest rounds it up: more than
/// half, or exactly half with an odd result (ties to even).
template <class U>
U shift_rounding(U a, int s, bool& round_up) {
  const U q = a >> s;
  const U rem = a & ((U{1} << s) - 1);
  const U half = U{1} << (s - 1);
  round_up = rem > half || (rem == half && (q & 1));
  return q;
}

/// The nine significant digits of v = m * 2^e (correctly rounded, ties to even) and
/// the decimal exponent of the first one. False when the exact scaled value does not
/// fit 128 bits (very large or very small magnitudes): the caller falls back.
bool nine_digits(double v, std::uint64_t m, int e, std::uint32_t& digits, int& exp10) {
  const int bits = 64 - std::countl_zero(m);
  // floor(log10(2^b)) for b = floor(log2(v)) is the decimal exponent or one less;
  // the comparison picks the right one but for values within rounding of a power
  // of ten, which the loop below corrects.
  int k = ((e + bits - 1) * 78913) >> 18;
  if (k >= -33 && k < 32 && v >= kPow10Double[static_cast<std::size_t>(k + 33)]) ++k;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int p = kDigits - 1 - k;  // scale so that 10^8 <= v * 10^p < 10^9
    if (p < 0 || p >= static_cast<int>(kPow10.size())) return false;
    const auto power = static_cast<std::size_t>(p);
    // v * 10^p = m * 10^p * 2^e exactly: in 64 bits for floats of ordinary magnitude
    // (the common case, cheaper shifts), else in 128 bits.
    std::uint64_t q;
    bool round_up = false;
    if (e < 0 && e > -64 && bits + kPow10Bits[power] <= 64) {
      q = shift_rounding(m * static_cast<std::uint64_t>(kPow10[power]), -e, round_up);
    } else {
      if (bits + kPow10Bits[power] > 128) return false;
      const U128 a = p <= 19 ? static_cast<U128>(m) * static_cast<std::uint64_t>(kPow10[power])
                             : static_cast<U128>(m) * kPow10[power];
      if (e >= 0 && bit_length(a) + e > 127) return false;
      if (e < -127) return false;
      const U128 wide = e >= 0 ? a << e : shift_rounding(a, -e, round_up);
      if (wide >= kHigh) {
        ++k;
        continue;
      }
      q = static_cast<std::uint64_t>(wide);
    }
    if (q >= kHigh) {
      ++k;
      continue;
    }
    if (q < kLow) {
      --k;
      continue;
    }
    if (round_up && ++q == kHigh) {  // 999999999.5 rounds to 10^9
      q = kLow;
      ++k;
    }
    digits = static_cast<std::uint32_t>(q);
    exp10 = k;
    return true;
  }
  return false;
}

char* write_special(char* out, bool negative, const char* word) {
  if (negative) *out++ = '-';
  std::memcpy(out, word, std::strlen(word));
  return out + std::strlen(word);
}

}  // namespace

char* format_g9(char* out, double v) noexcept {
  const auto raw = std::bit_cast<std::uint64_t>(v);
  const bool negative = raw >> 63;
  const int biased = static_cast<int>((raw >> 52) & 0x7FF);
  const std::uint64_t fraction = raw & ((std::uint64_t{1} << 52) - 1);
  if (biased == 0x7FF) return write_special(out, negative, fraction ? "nan" : "inf");
  if (biased == 0 && fraction == 0) return write_special(out, negative, "0");
  std::uint64_t m = biased ? fraction | (std::uint64_t{1} << 52) : fraction;
  int e = biased ? biased - 1075 : -1074;
  const int zeros = std::countr_zero(m);
  m >>= zeros;
  e += zeros;

  std::uint32_t q;
  int k;
  // The fast path assembles text in little-endian registers.
  if (std::endian::native != std::endian::little || !nine_digits(negative ? -v : v, m, e, q, k)) {
    // Magnitudes beyond the 128-bit fast path: the standard library's exact
    // conversion, which is specified as printf's.
    return std::to_chars(out, out + kMaxG9Chars, v, std::chars_format::general, kDigits).ptr;
  }
  // The digits as ASCII bytes in registers, stored whole: byte arrays written piece
  // by piece and read back would stall on store forwarding.
  const std::uint32_t top5 = q / 10000, low4 = q % 10000;  // short chains of multiplications
  const char first = static_cast<char>('0' + top5 / 10000);
  const std::uint64_t rest = eight_digits(top5 % 10000, low4);  // digits 2-9, first in the low byte
  const std::uint64_t values = rest - 0x3030303030303030u;  // each byte 0..9
  // Significant digits without trailing zeros (the first digit is never 0).
  const int used = values ? kDigits - std::countl_zero(values) / 8 : 1;

  if (negative) *out++ = '-';
  if (k < -4 || k >= kDigits) {  // d.ddde+XX
    out[0] = first;
    out[1] = '.';
    std::memcpy(out + 2, &rest, 8);
    out += used > 1 ? used + 1 : 1;
    *out++ = 'e';
    *out++ = k < 0 ? '-' : '+';
    const int a = k < 0 ? -k : k;
    if (a >= 100) *out++ = static_cast<char>('0' + a / 100);
    std::memcpy(out, kPairs + 2 * (a % 100), 2);
    out += 2;
  } else if (k >= 0) {  // ddd.ddd: the point goes after digit k + 1
    const U128 all = static_cast<unsigned char>(first) | (static_cast<U128>(rest) << 8);
    const int cut = 8 * (k + 1);
    const U128 low = all & ((U128{1} << cut) - 1);
    const U128 text = low | (U128{'.'} << cut) | ((all >> cut) << (cut + 8));
    std::memcpy(out, &text, 16);
    out += used > k + 1 ? used + 1 : k + 1;
  } else {  // 0.000ddd
    std::memcpy(out, "0.0000", 6);
    out[1 - k] = first;
    std::memcpy(out + 2 - k, &rest, 8);
    out += 1 - k + used;
  }
  return out;
}

}  // namespace sfl
