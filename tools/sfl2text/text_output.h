// Shared by sfl2text and text2sfl: buffered text output (a file written atomically, or
// standard output), exit codes, and how errors and warnings are reported.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sfl/error.h"
#include "sfl/files.h"
#include "sfl/number_text.h"

namespace sfl2text {

/// Exit codes shared by the tools (docs/conventions.md).
inline constexpr int kExitOk = 0, kExitBadInput = 1, kExitUsage = 2;

/// The exit code for a failure: usage errors 2, everything else 1.
inline int exit_code(const sfl::Error& e) {
  return e.kind() == sfl::ErrorKind::Usage ? kExitUsage : kExitBadInput;
}

/// Prints "TOOL: warning: FILE: WHAT (byte N)" to stderr.
void print_warning(const char* tool, const sfl::Warning& w);

/// Text written through a buffer to an sfl::AtomicFile, or to standard output for
/// the name "-". Nothing reaches the target file before finish(); every write is
/// checked (sfl::Error naming the file, or "<stdout>").
class TextOutput {
 public:
  explicit TextOutput(const std::filesystem::path& path);

  /// Room for `n` characters at the returned pointer; commit() takes the end.
  char* reserve(std::size_t n) {
    if (buf_.size() - used_ < n) make_room(n);
    return buf_.data() + used_;
  }
  void commit(char* end) {
    used_ = static_cast<std::size_t>(end - buf_.data());
    if (used_ >= kFlushAt) flush();
  }
  void write(std::string_view text);
  /// Flushes and, for a file, renames it into place.
  void finish();

 private:
  static constexpr std::size_t kFlushAt = std::size_t{1} << 20;
  void make_room(std::size_t n);
  void flush();

  std::optional<sfl::AtomicFile> file_;  // empty: standard output
  std::vector<char> buf_;
  std::size_t used_ = 0;
  std::uint64_t written_ = 0;
};

/// Appends " " (unless `first`) and `v` as %.9g.
inline char* put_number(char* p, double v, bool first) {
  if (!first) *p++ = ' ';
  return sfl::format_g9(p, v);
}

}  // namespace sfl2text
