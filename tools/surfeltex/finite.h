#pragma once
/// @file finite.h
/// @brief The check every floating-point option takes: CLI11's Range, PositiveNumber and
/// NonNegativeNumber compare with < and >, which NaN passes, and accept infinity.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

namespace surfeltex::cli {

/// Refuses "nan", "inf" and numbers beyond the double range (a usage error, exit 2); other
/// text is left to the option's own conversion.
inline CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (end == text.c_str()) return {};
        return std::isfinite(value) ? std::string() : "must be a finite number, not " + text;
      },
      "FINITE");
}

} // namespace surfeltex::cli
