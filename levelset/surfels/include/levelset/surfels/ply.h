#pragma once
/// @file ply.h
/// @brief Surfels as PLY: one `vertex` element, one vertex per surfel, with the property names
/// MeshLab, CloudCompare and Open3D read (docs/user-guide.md, "PLY output"):
///
///   x y z, nx ny nz          float (double when SurfelTable::double_precision)
///   red green blue alpha     uchar, when the model has colours
///   radius                   float (double as above); MeshLab reads it as the point size
///   texture_u texture_v      float, when mapped: MeshLab's per-vertex texture coordinates
///                            (it reads texture_u/texture_v or s/t, not u/v)
///   texture_id               uchar, when the model has flags: FLAGS bits 28-30
///   theta phi                float, the stored parameterization (radians, sfl_bridge.h)
///   sfl_flags                uint, the SFL FLAGS word (not `flags`: MeshLab reads a vertex
///                            property `flags` as its own bits, where bit 0 deletes the vertex)
///
/// The header names the textures: `comment texture ID NAME` per ID, and MeshLab's
/// `comment TextureFile NAME` in ID order. Every value is written exactly (binary, or the
/// shortest text that reads back to the same float), so writing and reading back loses nothing.

#include "levelset/surfels/model.h"
#include "levelset/surfels/surfel_table.h"

#include <filesystem>
#include <string>
#include <string_view>

namespace levelset::surfels {

/// The whole PLY file of the table. @throw Error (BadInput) if the table's arrays differ in size
[[nodiscard]] std::string ply_bytes(const SurfelTable& table, PlyEncoding encoding);
/// Writes ply_bytes() through an AtomicFile. @throw Error (BadInput) as ply_bytes(), (Internal) on an I/O error
void write_ply(const SurfelTable& table, const std::filesystem::path& path, PlyEncoding encoding);

/// Reads the vertex element of a PLY file (ASCII, binary little- or big-endian; other elements
/// are skipped): x y z and nx ny nz are required; radius, colours, texture coordinates
/// (texture_u/texture_v, u/v or s/t), theta/phi and sfl_flags (or flags) are read when present.
/// @param name the file name used in errors
/// @throw Error (BadInput, with the file and the line or byte offset) on a malformed header,
///        a vertex count the data cannot hold, a short file, a value that is not a number of
///        its type, a non-finite coordinate or a colour outside 0..255
[[nodiscard]] SurfelTable parse_ply(std::string_view bytes, const std::string& name);
/// parse_ply() of a file. @throw Error (BadInput) if it cannot be read, else as parse_ply()
[[nodiscard]] SurfelTable read_ply(const std::filesystem::path& path);

/// True if the file's PLY header declares vertex properties `theta` and `phi` (a stored
/// parameterization, as write_ply() writes it). False for anything else, unreadable files included.
[[nodiscard]] bool ply_has_parameterization(const std::filesystem::path& path);

} // namespace levelset::surfels
