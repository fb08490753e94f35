#include "levelset/base/error.h"

#include <sfl/error.h>

namespace levelset {

std::string_view to_string(ErrorKind kind) {
  switch (kind) {
  case ErrorKind::BadInput: return "bad input";
  case ErrorKind::Usage: return "usage";
  case ErrorKind::Cancelled: return "cancelled";
  case ErrorKind::Internal: return "internal";
  }
  return "?";
}

Error::Error(ErrorKind kind, std::string message, ErrorContext context)
    : kind_(kind), message_(std::move(message)), context_(std::move(context)) {
  if (!context_.file.empty()) what_ += context_.file + ": ";
  if (context_.line) what_ += "line " + std::to_string(*context_.line) + ": ";
  if (context_.byte_offset) what_ += "byte " + std::to_string(*context_.byte_offset) + ": ";
  if (context_.surfel) what_ += "surfel " + std::to_string(*context_.surfel) + ": ";
  what_ += message_;
}

Error from_sfl_error(const sfl::Error& error, ErrorKind kind) {
  ErrorContext context{.file = error.file()};
  if (error.offset() != sfl::Error::kNoOffset) context.byte_offset = error.offset();
  return Error(kind, error.message(), std::move(context));
}

} // namespace levelset
