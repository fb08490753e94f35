#pragma once
/// @file atomic_file.h
/// @brief The one way the levelset libraries and their programs write a file: into a
/// temporary file of a unique name in the target's folder, flushed to disk and renamed over
/// the target at the end, so a reader never sees half a file and a failed write leaves the
/// old file (or none) and no temporary behind.

#include <filesystem>
#include <string_view>

namespace levelset {

class AtomicFile {
public:
  /// Creates the temporary file ".NAME.XXXXXX.EXT" beside `target` (the extension kept, so a
  /// writer that picks the format from it, such as OpenImageIO, sees the target's).
  /// @throw Error (Internal) naming the target if it cannot be created
  explicit AtomicFile(std::filesystem::path target);
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  /// Where to write (for writers that open a file by name).
  [[nodiscard]] const std::filesystem::path& temporary_path() const { return temporary_; }
  /// Appends bytes to the temporary file. @throw Error (Internal) on a failed write
  void write(std::string_view bytes);
  /// Flushes the temporary file to disk and renames it over the target.
  /// @throw Error (Internal) if that fails (the target is then untouched)
  void commit();

private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Writes `bytes` to `target` through an AtomicFile.
void write_file_atomically(const std::filesystem::path& target, std::string_view bytes);

} // namespace levelset
