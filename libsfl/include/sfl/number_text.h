/// @file number_text.h
/// @brief Numbers as the dump format prints them: the text of C `printf("%.9g")`.
///
/// Nine significant digits identify every float exactly, so `%.9g` is the format of
/// the canonical dump (tests/data/sfl/README.md) and of sfl2text's columns. This is
/// the same text as glibc's `snprintf(buf, n, "%.9g", v)` in the C locale, byte for
/// byte, for every double: correctly rounded (ties to even), trailing zeros removed,
/// exponent with a sign and at least two digits (`1e+10`, `9.99999975e-06`), and
/// `inf`, `-inf`, `nan`, `-nan`, `0`, `-0` for the special values. It never allocates,
/// never depends on the locale and is several times faster than snprintf.
#pragma once

#include <cstddef>
#include <string>

namespace sfl {

/// Longest text format_g9() writes ("-1.23456789e-308" is 16 characters).
inline constexpr std::size_t kMaxG9Chars = 24;

/// Writes `v` as `%.9g` to `out` (at least kMaxG9Chars bytes free, no terminating
/// NUL) and returns the end of the text.
char* format_g9(char* out, double v) noexcept;

/// Appends `v` as `%.9g` to `text`.
inline void append_g9(std::string& text, double v) {
  char b[kMaxG9Chars];
  text.append(b, format_g9(b, v));
}

}  // namespace sfl
