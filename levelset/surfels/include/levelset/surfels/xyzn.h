#pragma once
/// @file xyzn.h
/// @brief The one reader and writer of the text surfel format `.xyzn`: one surfel a line,
/// `x y z nx ny nz [radius [r g b]]`, colours 0..255; blank lines and lines starting with
/// '#' are skipped; every line has the column count of the first.

#include "levelset/surfels/cloud.h"

#include <filesystem>
#include <iosfwd>
#include <string>

namespace levelset::surfels {

/// Parses `.xyzn` text. Normals are normalised; radii completed by complete_radii() (a 6-column
/// file, or a radius of 0). @param name the file name used in errors.
/// @throw Error (BadInput, with the file and line) on a malformed line: not 6, 7 or 10 numbers,
///        another count than the first line's, a value that is not finite, a zero normal, a
///        negative radius or a colour outside 0..255; or when there are no surfels
[[nodiscard]] SurfelCloud parse_xyzn(std::istream& in, const std::string& name);
/// Reads a `.xyzn` file. @throw Error (BadInput) if it cannot be opened, else as parse_xyzn()
[[nodiscard]] SurfelCloud read_xyzn(const std::filesystem::path& path);
/// Writes the cloud as `.xyzn` (10 columns with colours, else 7; %.9g) through an AtomicFile.
/// @throw Error (BadInput) if the arrays differ in size, (Internal) on an I/O error
void write_xyzn(const SurfelCloud& cloud, const std::filesystem::path& path);

} // namespace levelset::surfels
