#include "sfl/error.h"

#include "detail.h"

#include <utility>

namespace sfl {
namespace {
std::string compose(const std::string& file, std::uint64_t offset, const std::string& message) {
  std::string s = file + ": " + message;
  if (offset != Error::kNoOffset) s += " (byte " + std::to_string(offset) + ")";
  return s;
}
}  // namespace

Error::Error(std::string file, std::uint64_t offset, std::string message)
    : Error(ErrorKind::BadInput, std::move(file), offset, std::move(message)) {}

Error::Error(ErrorKind kind, std::string file, std::uint64_t offset, std::string message)
    : std::runtime_error(compose(file, offset, message)),
      kind_(kind),
      file_(std::move(file)),
      offset_(offset),
      message_(std::move(message)) {}

std::string Warning::text() const { return compose(file, offset, message); }

Error detail::out_of_memory(const std::string& file, std::uint64_t size) {
  return Error(ErrorKind::BadInput, file, Error::kNoOffset,
               "out of memory reading the file (" + std::to_string(size) + " bytes)");
}

}  // namespace sfl
