/// @file error.h
/// @brief The one exception type of libsfl and its warnings.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace sfl {

/// What kind of failure an Error reports; programs map it to their exit code
/// (docs/conventions.md: BadInput and Io exit 1, Usage exits 2).
enum class ErrorKind : std::uint8_t {
  BadInput,  ///< an input is missing, unreadable, not a regular file, or malformed
  Usage,     ///< the request cannot be carried out as asked (e.g. an output that is an input)
  Io,        ///< writing failed (disk full, file size limit, permissions, rename)
};

/// Thrown by every failing libsfl operation (reading, writing, API misuse).
///
/// what() reads `FILE: WHAT (byte N)`: the file (or buffer name), what was
/// expected or went wrong, and the byte offset in the file where the problem
/// was found. Offset is kNoOffset for errors not tied to a position.
class Error : public std::runtime_error {
 public:
  static constexpr std::uint64_t kNoOffset = ~std::uint64_t{0};

  /// An error of kind BadInput.
  Error(std::string file, std::uint64_t offset, std::string message);
  Error(ErrorKind kind, std::string file, std::uint64_t offset, std::string message);

  ErrorKind kind() const noexcept { return kind_; }
  /// File name or buffer name ("<memory>" by default for buffers).
  const std::string& file() const noexcept { return file_; }
  /// Byte offset in the file, or kNoOffset.
  std::uint64_t offset() const noexcept { return offset_; }
  /// The bare message (without file and offset).
  const std::string& message() const noexcept { return message_; }

 private:
  ErrorKind kind_;
  std::string file_;
  std::uint64_t offset_;
  std::string message_;
};

/// Something a reader tolerated, as the original library does, but a user should
/// hear about (docs/libsfl.md, "Warnings"). Same parts as an Error.
struct Warning {
  std::string file;
  std::uint64_t offset = Error::kNoOffset;
  std::string message;
  /// `FILE: WHAT (byte N)`, like Error::what().
  std::string text() const;
};

/// Receives the warnings of a read, in file order.
using WarningHandler = std::function<void(const Warning&)>;

}  // namespace sfl
