#pragma once
/// @file sfl_bridge.h
/// @brief The one bridge between SFL scenes (libsfl) and surfel clouds, both ways, and the
/// SFL fields surfeltex writes.
///
/// All surfels of the default resolution of every surfel set, in set order, form one cloud
/// of #S surfels in world coordinates: positions through the set's transform, normals
/// through the inverse transpose of its linear part, radii scaled by cbrt |det| of it (the
/// splat's size in the world), then complete_radii(). Results are written back to the same
/// places, in each set's object coordinates where they are geometric.
///
/// SFL fields written (docs/map.md):
///  - NORMAL_INFO_THETA_PHI (2 x f32 per surfel): the surfel's direction on the parameter
///    sphere as (theta, phi) in radians in the world frame (theta from +Z, phi from +X
///    towards +Y).
///  - TEXTURE_UV: the mapped (u, v) (v = 0 is the top image row).
///  - DIFFUSE_COLOR: the looked-up colour (RGB; an existing colour model is kept).
///  - FLAGS bits 28-30: the surfel's texture ID (0-7); bit 31: set when surfeltex mapped the
///    surfel; bit 27: set on a surfel surfeltex inserted (`map --upsample`). Bits 0-27 are kept
///    as they were by the mapping.

#include "levelset/surfels/cloud.h"

#include <sfl/scene.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace levelset::surfels {

inline constexpr unsigned kFlagsTextureShift = 28;          ///< FLAGS bits 28-30: texture ID
inline constexpr std::uint32_t kFlagsTextureMask = 0x7u << kFlagsTextureShift;
inline constexpr std::uint32_t kFlagsMapped = 1u << 31;    ///< FLAGS bit 31: mapped by surfeltex
/// FLAGS bit 27: inserted by surfeltex (upsampling); Pointshop3D's own flags end at bit 12.
inline constexpr std::uint32_t kFlagsInserted = 1u << 27;

/// Number of surfels of the scene (the default resolution of every set).
[[nodiscard]] std::size_t surfel_count(const sfl::Scene& scene);

/// The surfels of a scene in world coordinates (see the file comment). Colours when every set
/// stores an RGB, RGBA, L or LA diffuse colour.
/// @throw Error (BadInput, with the surfel index of the set's first surfel) if a set has no
///        positions or normals, or the scene has no surfels
[[nodiscard]] SurfelCloud cloud_from_scene(const sfl::Scene& scene);

/// A one-set scene storing positions, normals, radii (and RGB colours if the cloud has them).
/// @throw Error (BadInput) if the cloud's arrays differ in size
[[nodiscard]] sfl::Scene scene_from_cloud(const SurfelCloud& cloud, const std::string& title = "surfeltex");

/// Moves the scene's surfels to world positions and normals (#S each), stored in each set's
/// object coordinates. @throw Error (BadInput) on a size mismatch
void store_surfels(sfl::Scene& scene, std::span<const Vec3> positions, std::span<const Vec3> normals);

/// Stores unit sphere directions (#S, world orientation) as NORMAL_INFO_THETA_PHI.
/// @throw Error (BadInput) on a size mismatch
void store_directions(sfl::Scene& scene, std::span<const Vec3> directions);
/// True if every non-empty set stores NORMAL_INFO_THETA_PHI.
[[nodiscard]] bool has_directions(const sfl::Scene& scene);
/// The stored directions (#S). @throw Error (BadInput) if the scene has none
[[nodiscard]] std::vector<Vec3> stored_directions(const sfl::Scene& scene);
/// What store_directions() followed by stored_directions() gives back: the directions
/// rounded to float angles (about 1e-7 rad). A run that computes directions works on these,
/// so it measures and maps the map every later run reads (a part crowded below that
/// precision collapses in both).
[[nodiscard]] std::vector<Vec3> round_to_stored(std::span<const Vec3> directions);

/// The texture ID of every surfel (#S): FLAGS bits 28-30 where bit 31 (mapped) is set, else 0.
[[nodiscard]] std::vector<std::uint8_t> stored_texture_ids(const sfl::Scene& scene);
/// Texture coordinates stored in every set (#S), or empty.
[[nodiscard]] std::vector<Vec2> stored_texture_uvs(const sfl::Scene& scene);
/// Stores sRGB colours in [0, 1] (#S) as DIFFUSE_COLOR (RGB added where a set has no colour).
void store_colours(sfl::Scene& scene, std::span<const Vec3> colours);
/// Stores texture coordinates (#S) as TEXTURE_UV.
void store_texture_uvs(sfl::Scene& scene, std::span<const Vec2> uvs);
/// Stores a texture mapping: TEXTURE_UV, DIFFUSE_COLOR and the FLAGS texture ID and mapped
/// bits (#S each). @throw Error (BadInput) on a size mismatch or a texture ID above 7
void store_texture_mapping(sfl::Scene& scene, std::span<const std::uint8_t> texture_ids,
                           std::span<const Vec2> uvs, std::span<const Vec3> colours);

/// Surfels to add to a scene, each after the last surfel of the set its parent (an existing
/// surfel) belongs to, in the given order.
struct InsertedSurfels {
  std::vector<std::size_t> parent; ///< #I indices of existing surfels (scene order)
  SurfelCloud surfels;             ///< #I world positions, unit normals, radii; sRGB colours or none
  std::vector<Vec3> directions;    ///< #I sphere directions (world orientation), or none
  std::vector<Vec2> uvs;           ///< #I texture coordinates, or none
  std::vector<std::uint32_t> flags; ///< #I FLAGS words, or none

  [[nodiscard]] std::size_t size() const { return parent.size(); }
};

/// Appends the surfels to the default resolutions of their parents' sets. Every property of a
/// new surfel is its parent's, except those InsertedSurfels gives (positions and normals in
/// the set's object coordinates, radii scaled back by the set's transform; DIFFUSE_COLOR,
/// NORMAL_INFO_THETA_PHI, TEXTURE_UV, FLAGS where the set stores them). The existing surfels
/// keep every stored value, compressed normal codes included.
/// @throw Error (BadInput) for a parent out of range or arrays of other sizes
void insert_surfels(sfl::Scene& scene, const InsertedSurfels& inserted);

/// The number of surfels whose FLAGS carry kFlagsInserted.
[[nodiscard]] std::size_t inserted_surfel_count(const sfl::Scene& scene);

} // namespace levelset::surfels
