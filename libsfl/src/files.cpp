#include "sfl/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <new>
#include <system_error>
#include <utility>

#include "detail.h"
#include "sfl/error.h"

namespace sfl {
namespace {

namespace fs = std::filesystem;

std::string errno_text(int err) { return std::strerror(err); }

/// "a directory", "a FIFO (named pipe)", ... for a file type that is not regular.
std::string describe_type(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

[[noreturn]] void not_regular(const std::string& name, mode_t mode) {
  throw Error(ErrorKind::BadInput, name, Error::kNoOffset,
              "is " + describe_type(mode) + ", not a regular file");
}

struct stat stat_input(const std::string& name) {
  struct stat st {};
  if (::stat(name.c_str(), &st) != 0)
    throw Error(ErrorKind::BadInput, name, Error::kNoOffset, "cannot open: " + errno_text(errno));
  if (!S_ISREG(st.st_mode)) not_regular(name, st.st_mode);
  return st;
}

}  // namespace

// ---- inputs -----------------------------------------------------------------

void check_input_file(const fs::path& path) { stat_input(path.string()); }

InputFile::InputFile(const fs::path& path) : name_(path.string()) {
  const struct stat before = stat_input(name_);
  // Non-blocking: should a FIFO have replaced the file since the stat, opening it must
  // not wait for a writer. Regular files ignore the flag.
  fd_ = ::open(name_.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd_ < 0)
    throw Error(ErrorKind::BadInput, name_, Error::kNoOffset, "cannot open: " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode) || st.st_ino != before.st_ino ||
      st.st_dev != before.st_dev) {
    const mode_t mode = st.st_mode;
    ::close(fd_);
    fd_ = -1;
    if (!S_ISREG(mode)) not_regular(name_, mode);
    throw Error(ErrorKind::BadInput, name_, Error::kNoOffset,
                "changed while being opened; try again");
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

InputFile::InputFile(InputFile&& other) noexcept
    : name_(std::move(other.name_)),
      fd_(std::exchange(other.fd_, -1)),
      size_(other.size_) {}

InputFile& InputFile::operator=(InputFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    name_ = std::move(other.name_);
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
  }
  return *this;
}

void InputFile::read_at(std::uint64_t offset, void* dst, std::size_t n) const {
  auto* p = static_cast<std::uint8_t*>(dst);
  while (n > 0) {
    ssize_t got = ::pread(fd_, p, n, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0)
      throw Error(ErrorKind::BadInput, name_, offset, "read failed: " + errno_text(errno));
    if (got == 0)
      throw Error(ErrorKind::BadInput, name_, offset,
                  "unexpected end of file (the file is shorter than when it was opened)");
    p += got;
    offset += static_cast<std::uint64_t>(got);
    n -= static_cast<std::size_t>(got);
  }
}

namespace {

template <class Bytes>
Bytes read_whole(const InputFile& file) {
  Bytes bytes;
  try {
    bytes.resize(static_cast<std::size_t>(file.size()));
  } catch (const std::bad_alloc&) {
    throw detail::out_of_memory(file.name(), file.size());
  }
  file.read_at(0, bytes.data(), bytes.size());
  return bytes;
}

}  // namespace

std::vector<std::uint8_t> InputFile::read_all() const {
  return read_whole<std::vector<std::uint8_t>>(*this);
}

std::string InputFile::read_text() const { return read_whole<std::string>(*this); }

// ---- the output gate ----------------------------------------------------------

namespace {

/// Where an output will end up: the existing file (compared with equivalent()), or
/// for a new file its absolute path with the existing folders resolved.
struct OutputTarget {
  fs::path given;
  bool exists = false;
  fs::path resolved;
};

bool same_target(const OutputTarget& a, const OutputTarget& b) {
  if (a.exists && b.exists) {
    std::error_code ec;
    return fs::equivalent(a.given, b.given, ec);
  }
  return !a.exists && !b.exists && a.resolved == b.resolved;
}

[[noreturn]] void refuse(const fs::path& output, const std::string& why) {
  throw Error(ErrorKind::Usage, output.string(), Error::kNoOffset, why);
}

}  // namespace

void check_outputs(std::span<const fs::path> inputs, std::span<const fs::path> outputs) {
  std::vector<OutputTarget> seen;
  for (const fs::path& out : outputs) {
    if (out == "-") continue;
    if (out.empty()) refuse(out, "empty output file name");
    OutputTarget t{out, false, {}};
    struct stat st {};
    if (::stat(out.c_str(), &st) == 0) {
      if (!S_ISREG(st.st_mode))
        refuse(out, "exists and is " + describe_type(st.st_mode) +
                        ", not a regular file; refusing to write over it");
      t.exists = true;
      for (const fs::path& in : inputs) {
        std::error_code ec;
        if (fs::equivalent(out, in, ec))
          refuse(out, "is the input " + in.string() +
                          " (the same file); refusing to overwrite an input");
      }
    } else {
      std::error_code ec;
      fs::path folder = fs::absolute(out, ec).parent_path();
      if (ec || !fs::is_directory(folder, ec))
        refuse(out, "cannot be written: the folder " + folder.string() + " does not exist");
      t.resolved = fs::weakly_canonical(fs::absolute(out), ec);
      if (ec) t.resolved = fs::absolute(out).lexically_normal();
    }
    for (const OutputTarget& other : seen)
      if (same_target(t, other))
        refuse(out, "is also the output " + other.given.string() +
                        " of this run (the same file)");
    seen.push_back(std::move(t));
  }
}

// ---- atomic writes ----------------------------------------------------------

namespace {

/// A fresh name for the temporary file: the target's name behind a dot (hidden), a
/// suffix unique in this process and very likely across processes, and the extension.
fs::path temp_name(const fs::path& target, unsigned attempt) {
  static std::atomic<unsigned> counter{0};
  static constexpr char kAlphabet[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  auto seed = static_cast<std::uint64_t>(
                  std::chrono::steady_clock::now().time_since_epoch().count()) ^
              (static_cast<std::uint64_t>(::getpid()) << 32) ^ (counter.fetch_add(1) * 7919u) ^
              attempt;
  std::string suffix;
  for (int i = 0; i < 6; ++i) {
    seed = seed * 6364136223846793005u + 1442695040888963407u;
    suffix += kAlphabet[(seed >> 33) % 36];
  }
  fs::path folder = target.parent_path();
  // The target's extension ends the name too, for writers that pick the format from it.
  std::string leaf = "." + target.filename().string() + ".tmp" + suffix + target.extension().string();
  return folder.empty() ? fs::path(leaf) : folder / leaf;
}

}  // namespace

AtomicFile::AtomicFile(const fs::path& target) : target_(target) {
  if (target_.empty() || !target_.has_filename())
    throw Error(ErrorKind::Usage, target_.string(), Error::kNoOffset, "not a file name");
  // The rename would replace a device node, a FIFO or a folder's entry with a regular file.
  struct stat existing {};
  if (::stat(target_.c_str(), &existing) == 0 && !S_ISREG(existing.st_mode))
    throw Error(ErrorKind::Usage, target_.string(), Error::kNoOffset, "exists and is not a regular file");
  for (unsigned attempt = 0; fd_ < 0; ++attempt) {
    temp_ = temp_name(target_, attempt);
    // 0666 like any new file (the umask applies), exclusive so no other file is reused.
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && (errno != EEXIST || attempt > 100)) {
      const int err = errno;
      temp_.clear();
      fs::path folder = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
      throw Error(ErrorKind::Io, target_.string(), Error::kNoOffset,
                  "cannot create a temporary file in " + folder.string() + ": " + errno_text(err));
    }
  }
  struct stat st {};
  if (::stat(target_.c_str(), &st) == 0 && S_ISREG(st.st_mode))
    ::fchmod(fd_, st.st_mode & 07777);  // the replacement keeps the permissions
}

AtomicFile::~AtomicFile() { discard(); }

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)),
      temp_(std::exchange(other.temp_, {})),
      fd_(std::exchange(other.fd_, -1)),
      size_(other.size_) {}

AtomicFile& AtomicFile::operator=(AtomicFile&& other) noexcept {
  if (this != &other) {
    discard();
    target_ = std::move(other.target_);
    temp_ = std::exchange(other.temp_, {});
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
  }
  return *this;
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
}

void AtomicFile::fail(const std::string& what, int err, std::uint64_t offset) {
  discard();
  throw Error(ErrorKind::Io, target_.string(), offset, what + ": " + errno_text(err));
}

void AtomicFile::write(const void* data, std::size_t n) {
  if (fd_ < 0)
    throw Error(ErrorKind::Io, target_.string(), Error::kNoOffset, "write after commit or failure");
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (n > 0) {
    ssize_t put = ::write(fd_, p, n);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) fail("write failed", put < 0 ? errno : ENOSPC, size_);
    p += put;
    size_ += static_cast<std::uint64_t>(put);
    n -= static_cast<std::size_t>(put);
  }
}

void AtomicFile::write_at(std::uint64_t offset, const void* data, std::size_t n) {
  if (fd_ < 0)
    throw Error(ErrorKind::Io, target_.string(), Error::kNoOffset, "write after commit or failure");
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (n > 0) {
    ssize_t put = ::pwrite(fd_, p, n, static_cast<off_t>(offset));
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) fail("write failed", put < 0 ? errno : ENOSPC, offset);
    p += put;
    offset += static_cast<std::uint64_t>(put);
    n -= static_cast<std::size_t>(put);
  }
}

void AtomicFile::commit() {
  if (fd_ < 0)
    throw Error(ErrorKind::Io, target_.string(), Error::kNoOffset, "commit after commit or failure");
  if (::fsync(fd_) != 0) fail("cannot sync the file to disk", errno, Error::kNoOffset);
  const int fd = std::exchange(fd_, -1);
  if (::close(fd) != 0) fail("write failed (on close)", errno, Error::kNoOffset);
  if (::rename(temp_.c_str(), target_.c_str()) != 0)
    fail("cannot rename the temporary file " + temp_.string() + " into place", errno,
         Error::kNoOffset);
  temp_.clear();
  // Make the rename itself durable; some file systems cannot sync a folder.
  fs::path folder = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
  int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

void write_file_atomically(const fs::path& path, std::string_view bytes) {
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

}  // namespace sfl
