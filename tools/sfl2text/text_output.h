// Shared helpers of sfl2text and text2sfl: number formatting and atomic text output.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

namespace sfl2text {

/// Appends `v` formatted with %.9g.
inline void append_number(std::string& out, double v) {
  char b[40];
  int n = std::snprintf(b, sizeof b, "%.9g", v);
  out.append(b, static_cast<std::size_t>(n));
}

/// Writes `text` to `path` through a temporary file in the same folder and a rename;
/// "-" writes to stdout. Throws sfl::Error on failure.
void write_text(const std::filesystem::path& path, const std::string& text);

/// Exit codes shared by the tools.
inline constexpr int kExitOk = 0, kExitBadInput = 1, kExitUsage = 2;

}  // namespace sfl2text
