#include "sfl/error.h"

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
    : std::runtime_error(compose(file, offset, message)),
      file_(std::move(file)),
      offset_(offset),
      message_(std::move(message)) {}

}  // namespace sfl
