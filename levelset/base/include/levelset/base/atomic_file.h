#pragma once
/// @file atomic_file.h
/// @brief The levelset libraries' face of sfl::AtomicFile, the project's one atomic writer: a
/// temporary file of a unique name beside the target (its extension kept, so a writer that
/// picks the format from it, such as OpenImageIO, sees the target's), flushed to disk and
/// renamed over the target at the end. A reader never sees half a file; a failed write leaves
/// the old file (or none) and no temporary behind. Failures are levelset::Error.

#include <sfl/files.h>

#include <filesystem>
#include <string_view>

namespace levelset {

class AtomicFile {
public:
  /// @throw Error (Usage) for a target that exists and is not a regular file, (Internal)
  ///        naming the target if the temporary file cannot be created
  explicit AtomicFile(const std::filesystem::path& target);

  [[nodiscard]] const std::filesystem::path& target() const { return file_.target(); }
  /// Where to write (for writers that open a file by name).
  [[nodiscard]] const std::filesystem::path& temporary_path() const { return file_.temp_path(); }
  /// Appends bytes to the temporary file. @throw Error (Internal) on a failed write
  void write(std::string_view bytes);
  /// Flushes the temporary file to disk and renames it over the target.
  /// @throw Error (Internal) if that fails (the target is then untouched)
  void commit();

private:
  sfl::AtomicFile file_;
};

/// Writes `bytes` to `target` through an AtomicFile.
void write_file_atomically(const std::filesystem::path& target, std::string_view bytes);

} // namespace levelset
