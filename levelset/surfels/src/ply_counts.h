#pragma once
// The PLY header's element counts checked against the file size, before a reader allocates
// for them (a 150-byte file must not make it reserve room for a billion vertices).

#include <string>
#include <string_view>

namespace levelset::surfels {

/// Every element instance takes at least its properties' bytes (binary: the sizes of their
/// types, a list at least its count; ASCII: a digit and a separator per property) and at
/// least one byte. The header must be well formed: the line "ply" first, a known format,
/// known property types and keywords, a line "end_header".
/// @throw Error (BadInput, naming `name`) for a malformed header or counts the file cannot hold
void check_ply_counts(std::string_view bytes, const std::string& name);

} // namespace levelset::surfels
