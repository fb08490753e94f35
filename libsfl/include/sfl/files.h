/// @file files.h
/// @brief The file gates every program of the project goes through: what may be read,
/// what may be written, and how a file is written.
///
/// - Inputs are regular files only. FIFOs, devices, sockets and directories are refused
///   at once, before anything is read, so a named pipe or `/dev/zero` can neither block
///   a program nor fill its memory.
/// - Outputs are checked before any work: an output that is one of the inputs (by any
///   spelling, through symbolic or hard links), another output of the same run, or an
///   existing non-regular file (device node, FIFO, directory) is refused.
/// - Every output is written by AtomicFile: a temporary file beside the target,
///   checked writes, `fsync`, then `rename` over the target. A failure at any point
///   leaves the previous file as it was and no temporary file behind.
///
/// All failures are sfl::Error naming the file: ErrorKind::BadInput for inputs,
/// ErrorKind::Usage for outputs the gate refuses, ErrorKind::Io for failed writes.
/// POSIX only (Linux, macOS), standard library otherwise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sfl {

/// Throws Error(BadInput) naming `path` unless it is an existing regular file (after
/// symbolic links), e.g. "in.sfl: is a FIFO (named pipe), not a regular file".
/// Opens nothing, so it never blocks: for validating every input before long work.
void check_input_file(const std::filesystem::path& path);

/// An input opened for reading, after the check of check_input_file(). The file is
/// opened without blocking (a FIFO swapped in after the check is refused too) and
/// checked again on the open descriptor.
class InputFile {
 public:
  /// @throw Error (BadInput) when the file is missing, unreadable or not a regular file.
  explicit InputFile(const std::filesystem::path& path);
  ~InputFile();
  InputFile(InputFile&& other) noexcept;
  InputFile& operator=(InputFile&& other) noexcept;
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  /// The path as given, for messages.
  const std::string& name() const { return name_; }
  /// Size in bytes when opened.
  std::uint64_t size() const { return size_; }
  /// The open descriptor (read-only), e.g. for mmap.
  int fd() const { return fd_; }

  /// Reads exactly `n` bytes at `offset`.
  /// @throw Error (BadInput, with the offset) on a read error or when the file ends early.
  void read_at(std::uint64_t offset, void* dst, std::size_t n) const;
  /// The whole file as bytes / as text.
  /// @throw Error (BadInput) naming the file when it cannot be read or does not fit in memory.
  std::vector<std::uint8_t> read_all() const;
  std::string read_text() const;

 private:
  std::string name_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

/// The output gate. Throws Error(Usage) naming the output when one of `outputs`
///  - resolves to the same file as one of `inputs` (std::filesystem::equivalent: any
///    spelling such as `./a.sfl`, symbolic links, hard links),
///  - resolves to the same file as another of `outputs` (also when neither exists yet),
///  - exists and is not a regular file (device node such as /dev/null, FIFO, directory),
///  - or lies in a folder that does not exist.
/// An output spelled "-" is the programs' name for standard output and is skipped.
/// Call it with every input and output of a run before doing any work.
void check_outputs(std::span<const std::filesystem::path> inputs,
                   std::span<const std::filesystem::path> outputs);

/// One file written atomically: the bytes go to a new temporary file in the target's
/// folder (`.NAME.tmpXXXXXX.EXT`, the target's extension kept for writers that pick the
/// format from it; created exclusively, permissions of the file it replaces
/// or 0666 minus the umask), and commit() syncs it to disk, renames it over the target
/// and syncs the folder. Until commit() succeeds the target is untouched; the
/// destructor removes the temporary file of an uncommitted writer (an exception, an
/// early return). Every write is checked. A symbolic link named as target is
/// replaced, not followed.
class AtomicFile {
 public:
  /// @throw Error (Io) when the temporary file cannot be created.
  explicit AtomicFile(const std::filesystem::path& target);
  ~AtomicFile();
  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&& other) noexcept;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends `n` bytes. @throw Error (Io, with the offset) when the write fails.
  void write(const void* data, std::size_t n);
  void write(std::string_view text) { write(text.data(), text.size()); }
  /// Overwrites `n` bytes at `offset` (< size()), e.g. to patch a count written earlier.
  void write_at(std::uint64_t offset, const void* data, std::size_t n);
  /// Bytes appended so far.
  std::uint64_t size() const { return size_; }

  /// Syncs, closes and renames the temporary file over the target, then syncs the
  /// folder (where the file system allows). @throw Error (Io) on failure; the
  /// temporary file is removed and the target left as it was.
  void commit();

  const std::filesystem::path& target() const { return target_; }
  /// The temporary file (empty once committed).
  const std::filesystem::path& temp_path() const { return temp_; }

 private:
  [[noreturn]] void fail(const std::string& what, int err, std::uint64_t offset);
  void discard() noexcept;

  std::filesystem::path target_, temp_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

/// Writes `bytes` to `path` through an AtomicFile.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace sfl
