#pragma once
/// @file error.h
/// @brief The one error type of the levelset libraries: what went wrong, of which kind, and
/// where (file, line or byte offset, surfel index).
///
/// Every module throws levelset::Error; programs catch it once, print what() and choose the
/// exit code from kind(). Cancellation is an Error of kind Cancelled (levelset::Cancelled),
/// so a caller that only reports errors never mistakes it for a failure of the input.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <string_view>

namespace sfl {
class Error;
}

namespace levelset {

enum class ErrorKind {
  BadInput,  ///< the data is malformed or cannot be mapped (exit code 1)
  Usage,     ///< an option or argument is out of range or contradicts another (exit code 2)
  Cancelled, ///< the interrupter asked to stop
  Internal,  ///< a numerical method failed (no convergence, a degenerate system) or an I/O error
};
/// "bad input", "usage", "cancelled", "internal".
[[nodiscard]] std::string_view to_string(ErrorKind kind);

/// Where an error was found; every field is optional.
struct ErrorContext {
  std::string file{};                       ///< the file read or written
  std::optional<std::size_t> line{};        ///< 1-based line of a text file
  std::optional<std::uint64_t> byte_offset{}; ///< offset in a binary file
  std::optional<std::size_t> surfel{};      ///< index of the surfel concerned
};

class Error : public std::exception {
public:
  Error(ErrorKind kind, std::string message, ErrorContext context = {});

  [[nodiscard]] ErrorKind kind() const { return kind_; }
  /// The message without the context.
  [[nodiscard]] const std::string& message() const { return message_; }
  [[nodiscard]] const ErrorContext& context() const { return context_; }
  /// "FILE: line L: byte B: surfel S: MESSAGE", with the parts of the context that are set.
  [[nodiscard]] const char* what() const noexcept override { return what_.c_str(); }

private:
  ErrorKind kind_;
  std::string message_;
  ErrorContext context_;
  std::string what_;
};

/// Shorthands for the common kinds.
[[nodiscard]] inline Error bad_input(std::string message, ErrorContext context = {}) {
  return Error(ErrorKind::BadInput, std::move(message), std::move(context));
}
[[nodiscard]] inline Error usage_error(std::string message) { return Error(ErrorKind::Usage, std::move(message)); }
[[nodiscard]] inline Error internal_error(std::string message, ErrorContext context = {}) {
  return Error(ErrorKind::Internal, std::move(message), std::move(context));
}

/// An sfl::Error as an Error of `kind`: its file and byte offset become the context.
[[nodiscard]] Error from_sfl_error(const sfl::Error& error, ErrorKind kind);

/// Thrown by an algorithm that was cancelled through its Interrupter.
class Cancelled final : public Error {
public:
  Cancelled() : Error(ErrorKind::Cancelled, "cancelled") {}
};

} // namespace levelset
