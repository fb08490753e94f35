/// @file error.h
/// @brief The one exception type of libsfl.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace sfl {

/// Thrown by every failing libsfl operation (reading, writing, API misuse).
///
/// what() reads `FILE: WHAT (byte N)`: the file (or buffer name), what was
/// expected or went wrong, and the byte offset in the file where the problem
/// was found. Offset is kNoOffset for errors not tied to a position.
class Error : public std::runtime_error {
 public:
  static constexpr std::uint64_t kNoOffset = ~std::uint64_t{0};

  Error(std::string file, std::uint64_t offset, std::string message);

  /// File name or buffer name ("<memory>" by default for buffers).
  const std::string& file() const noexcept { return file_; }
  /// Byte offset in the file, or kNoOffset.
  std::uint64_t offset() const noexcept { return offset_; }
  /// The bare message (without file and offset).
  const std::string& message() const noexcept { return message_; }

 private:
  std::string file_;
  std::uint64_t offset_;
  std::string message_;
};

}  // namespace sfl
