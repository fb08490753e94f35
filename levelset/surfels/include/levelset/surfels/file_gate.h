#pragma once
/// @file file_gate.h
/// @brief The file gates of the levelset libraries and their programs, over libsfl's
/// (sfl/files.h), with levelset::Error:
///  - an input is read only if it is a regular file (FIFOs, devices, directories are refused
///    at once and never opened in a way that could block);
///  - the outputs of a run are checked together, before any work, against its inputs
///    (models, textures, anchors, meshes) and each other.
/// Writes go through levelset::AtomicFile (levelset/base/atomic_file.h).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

namespace levelset::surfels {

/// @throw Error (BadInput) naming `path` unless it is an existing regular file (after
/// symbolic links), e.g. "in.ply: is a FIFO (named pipe), not a regular file". Opens nothing.
void check_input_file(const std::filesystem::path& path);

/// The whole of a regular file, read without blocking.
/// @throw Error (BadInput) naming the file: not a regular file, unreadable, larger than
/// `max_bytes`, or too large for the memory
[[nodiscard]] std::string read_input_file(const std::filesystem::path& path,
                                          std::uint64_t max_bytes = UINT64_MAX);

/// The output gate. @throw Error (Usage) naming the output when one of `outputs`
///  - is the same file as one of `inputs` (any spelling: `./a.sfl`, symbolic or hard links),
///  - is the same file as another of `outputs`,
///  - or exists and is not a regular file (a device node such as /dev/null, a FIFO, a folder).
/// Outputs in folders that do not exist yet are allowed (the writers create the folders);
/// "-" (standard output) is skipped.
void check_outputs(std::span<const std::filesystem::path> inputs,
                   std::span<const std::filesystem::path> outputs);

} // namespace levelset::surfels
