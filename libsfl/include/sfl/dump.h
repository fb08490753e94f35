/// @file dump.h
/// @brief The canonical text dump (tests/data/sfl/README.md, raw mode).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "sfl/scene.h"

namespace sfl {

/// Dump of a well-formed scene ("SFLDUMP 1 mode=raw" ... "END").
std::string dump(const Scene& scene);
/// Dump of file bytes. Never throws for damaged files: prints the error lines
/// of the dump format where the original library failed, and carries on.
std::string dump_bytes(std::span<const std::uint8_t> bytes);

}  // namespace sfl
