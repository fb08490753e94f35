#include "levelset/base/atomic_file.h"

#include "levelset/base/error.h"

#include <sfl/error.h>

#include <utility>

namespace levelset {
namespace {

/// Runs an sfl::AtomicFile operation, its refusals as usage errors and its I/O failures as
/// internal ones.
template <class Operation> decltype(auto) translated(Operation&& operation) {
  try {
    return std::forward<Operation>(operation)();
  } catch (const sfl::Error& e) {
    throw from_sfl_error(e, e.kind() == sfl::ErrorKind::Usage ? ErrorKind::Usage : ErrorKind::Internal);
  }
}

} // namespace

AtomicFile::AtomicFile(const std::filesystem::path& target)
    : file_(translated([&] { return sfl::AtomicFile(target); })) {}

void AtomicFile::write(std::string_view bytes) {
  translated([&] { file_.write(bytes); });
}

void AtomicFile::commit() {
  translated([&] { file_.commit(); });
}

void write_file_atomically(const std::filesystem::path& target, std::string_view bytes) {
  AtomicFile file(target);
  file.write(bytes);
  file.commit();
}

} // namespace levelset
