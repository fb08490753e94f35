/// @file dump.h
/// @brief The canonical text dump (tests/data/sfl/README.md, raw mode).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "sfl/scene.h"

namespace sfl {

/// Dump of a well-formed scene ("SFLDUMP 1 mode=raw" ... "END").
std::string dump(const Scene& scene);
/// Dump of file bytes. Never throws for damaged files: prints the error lines
/// of the dump format where the original library failed, and carries on.
std::string dump_bytes(std::span<const std::uint8_t> bytes);
/// The dump of a file, the same text as dump_bytes() of its bytes, streamed: the
/// structure is read first, then the surfels chunk by chunk, and the text goes to
/// `write` in pieces of about 64 kB. Memory stays bounded whatever the file's size.
/// Damaged files are dumped as by dump_bytes() (no exception for them).
/// @throw Error (BadInput) when the file cannot be opened (missing, not a regular file)
/// or read; whatever `write` throws.
void dump_file(const std::filesystem::path& path,
               const std::function<void(std::string_view)>& write);

}  // namespace sfl
