/// @file io.h
/// @brief Reading and writing SFL files and buffers; streaming reader/writer.
///
/// SFL is big-endian only (the format has no other byte order); libsfl reads
/// and writes big-endian on any host. All functions throw sfl::Error. Files are
/// opened through the input gate and written through the atomic writer of
/// sfl/files.h: regular files only, temporary file + fsync + rename.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sfl/error.h"
#include "sfl/scene.h"

namespace sfl {

namespace detail {
class RecordPlan;
}

/// How a file is read.
struct ReadOptions {
  /// Hears of each malformation the reader tolerates because the original library
  /// does (docs/libsfl.md, "Warnings"); by default they pass silently.
  WarningHandler on_warning;
};

/// Reads a whole file. Every count, size and offset is checked against the file size
/// before anything is allocated; running out of memory anyway is an Error naming the file.
/// @throw Error (BadInput) for a file that is missing, not a regular file or malformed.
Scene read_file(const std::filesystem::path& path, const ReadOptions& options = {});
/// Reads from memory; `name` appears in error messages.
Scene read_memory(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>",
                  const ReadOptions& options = {});

/// Writes a file through an AtomicFile (sfl/files.h): a temporary file in the target
/// folder, synced and renamed at the end; on failure the old file is left untouched
/// and the temporary file removed. @throw Error (Io) naming the file.
void write_file(const std::filesystem::path& path, const Scene& scene);
/// Writes to memory.
std::vector<std::uint8_t> write_memory(const Scene& scene);

/// Streaming reader for files larger than memory: reads the directory tree on
/// open (metadata only) and surfel records on demand, chunk by chunk.
class StreamReader {
 public:
  explicit StreamReader(const std::filesystem::path& path, const ReadOptions& options = {});
  /// From memory (the bytes must outlive the reader).
  StreamReader(std::span<const std::uint8_t> bytes, std::string name,
               const ReadOptions& options = {});
  ~StreamReader();
  StreamReader(StreamReader&&) noexcept;
  StreamReader& operator=(StreamReader&&) noexcept;

  /// Header and sets with all metadata; every resolution has size 0.
  const Scene& structure() const;
  /// Number of surfels of resolution `res` of set `set`.
  std::size_t num_surfels(std::size_t set, std::size_t res) const;
  /// Reads surfels [first, first + count) (clamped to the end) into `out`, which
  /// gets the set's columns and is resized to the number read. Returns that number.
  std::size_t read(std::size_t set, std::size_t res, std::size_t first, std::size_t count,
                   Resolution& out);
  /// As read(), but decodes only `properties` (those the set stores): `out` gets just
  /// their columns. For programs that need a few columns of a large file.
  std::size_t read(std::size_t set, std::size_t res, std::size_t first, std::size_t count,
                   Resolution& out, std::span<const Property> properties);

 private:
  std::size_t read_with(std::size_t set, std::size_t res, std::size_t first, std::size_t count,
                        Resolution& out, const detail::RecordPlan& plan);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Streaming writer: header first, then sets, resolutions and chunks of surfels.
/// Output goes to a temporary file in the target folder, renamed by finish().
/// Without finish() (e.g. on an exception) the temporary file is removed.
class StreamWriter {
 public:
  StreamWriter(const std::filesystem::path& path, const Header& header);
  ~StreamWriter();
  StreamWriter(StreamWriter&&) noexcept;
  StreamWriter& operator=(StreamWriter&&) noexcept;

  /// Starts a set; `set` gives metadata and properties (its resolutions are ignored).
  void begin_set(const SurfelSet& set);
  void begin_resolution();
  /// Appends surfels; `chunk` must have columns for the set's properties.
  void write(const Resolution& chunk);
  void end_resolution();
  void end_set();
  /// Completes the file and renames it into place.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sfl
