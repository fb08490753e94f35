#include "levelset/base/atomic_file.h"

#include "levelset/base/error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

namespace levelset {
namespace {

[[noreturn]] void fail(const std::filesystem::path& target, const std::string& what) {
  throw internal_error(what + ": " + std::strerror(errno), {target.string()});
}

} // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  // The rename would replace a device node, a FIFO or a folder's entry with a regular file.
  struct stat existing {};
  if (::stat(target_.c_str(), &existing) == 0 && !S_ISREG(existing.st_mode))
    throw usage_error(target_.string() + ": exists and is not a regular file");
  std::filesystem::path folder = target_.parent_path();
  if (folder.empty()) folder = ".";
  const std::string extension = target_.extension().string();
  std::string name = (folder / ("." + target_.stem().string() + ".XXXXXX" + extension)).string();
  fd_ = ::mkstemps(name.data(), int(extension.size()));
  if (fd_ < 0) fail(target_, "cannot create a temporary file in the target folder");
  temporary_ = name;
  // Keep the permissions of a file being replaced; a new file gets the usual 0644.
  ::fchmod(fd_, ::stat(target_.c_str(), &existing) == 0 ? existing.st_mode & 07777 : 0644);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temporary_.empty()) ::unlink(temporary_.c_str());
}

void AtomicFile::write(std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(target_, "write failed");
    bytes.remove_prefix(std::size_t(n));
  }
}

void AtomicFile::commit() {
  // A writer that opened temporary_path() by name has written and closed it by now; the
  // descriptor still refers to the same file.
  if (::fsync(fd_) != 0) fail(target_, "cannot flush the temporary file");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(target_, "cannot close the temporary file");
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) fail(target_, "cannot rename the temporary file");
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target, std::string_view bytes) {
  AtomicFile file(target);
  file.write(bytes);
  file.commit();
}

} // namespace levelset
