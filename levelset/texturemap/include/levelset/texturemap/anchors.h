#pragma once
/// @file anchors.h
/// @brief User anchors: surfel <-> texture coordinate correspondences, read from / written
/// to JSON. Qt-free; the viewer plugin edits the same `AnchorSet`.
///
/// JSON format (version 1):
/// @code
/// { "version": 1,
///   "anchors": [
///     { "surfel": 17,               "texture": 1, "uv": [0.25, 0.5] },
///     { "position": [0.1, 0.2, 0.3], "texture": 1, "uv": [0.75, 0.5] } ] }
/// @endcode
/// Each anchor names its surfel either by index ("surfel") or by a 3D position
/// ("position", snapped to the nearest surfel; then the anchor must lie within
/// `AnchorResolveOptions::max_snap_distance` of it). "texture" is an ID in 0..7
/// (default 0), "uv" the coordinate in that texture (v = 0 is the top image row), finite and
/// within [-kMaxAnchorUv, kMaxAnchorUv] (repeat wrapping takes it modulo 1, clamp to [0, 1]).
/// A top-level array of anchors is accepted as well.
///
/// A project file (the viewer's) adds two optional keys; a file without them reads as before:
/// @code
///   "textures": { "0": "stone.png", "1": "/data/wood.exr" },
///   "options": { "projection": "radial", "pole": [0, 0, 1], "no-repair": false, "wrap": "clamp" }
/// @endcode
/// and a texture's patch map (patch_map.h), per ID: `"patch_map": { "1": "surface", "2": "sphere" }`
/// (an ID not named takes the caller's choice, `surfeltex map --patch-map`).
/// "textures" names the image of each ID, relative to the JSON file's folder unless absolute.
/// "options" holds the options of `surfeltex run` under their long names (without "--"), the
/// choices spelt as the library's enum tables spell them; a missing option keeps its default.

#include "levelset/base/vec.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/texturemap/patch_mode.h"
#include "levelset/texturemap/textures.h"

#include <glm/vec2.hpp>

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace levelset::texturemap {

/// Highest texture ID + 1.
inline constexpr int kMaxTextures = 8;
/// Largest |u| and |v| of an anchor: beyond it a float texture coordinate (TEXTURE_UV) has no
/// fraction left to wrap, and 1e308 would be stored as infinity.
inline constexpr double kMaxAnchorUv = 1e6;

struct Anchor {
  std::optional<std::size_t> surfel; ///< surfel index, or
  std::optional<Vec3> position;      ///< a position snapped to the nearest surfel
  int texture = 0;                   ///< texture ID, 0..7
  glm::dvec2 uv{0.0};                ///< coordinate in that texture
};

/// The options a project file keeps: those of the parameterization (uv layout included) and
/// of the texture lookups.
struct ProjectOptions {
  spheremap::PipelineOptions pipeline;
  TextureOptions texture;
};

struct AnchorSet {
  std::vector<Anchor> anchors;
  /// Image per texture ID. read_anchors gives paths usable from the working folder (the
  /// file's folder prepended to relative ones); write_anchors stores them relative to the file.
  std::map<int, std::string> textures;
  std::optional<ProjectOptions> options; ///< written only when set
  std::map<int, PatchMap> patch_maps;    ///< "patch_map": a texture's own patch map
};

/// Parses anchor JSON. @param source name used in messages. @throw Error (BadInput, naming the anchor)
[[nodiscard]] AnchorSet parse_anchors(std::string_view json, const std::string& source = "anchors");
/// Reads an anchor JSON file; relative texture paths become relative to the file's folder.
/// @throw Error (BadInput: unreadable file or bad content)
[[nodiscard]] AnchorSet read_anchors(const std::string& path);
/// Serialises anchors (by index when set, else by position). Round-trips with parse_anchors.
[[nodiscard]] std::string anchors_to_json(const AnchorSet& anchors);
/// Writes anchors_to_json to a file (temporary file + rename), texture paths relative to its
/// folder. @throw Error (Internal) if it cannot be written
void write_anchors(const AnchorSet& anchors, const std::string& path);

/// An anchor bound to a surfel.
struct ResolvedAnchor {
  std::size_t surfel = 0;
  int texture = 0;
  glm::dvec2 uv{0.0};
};

struct AnchorResolveOptions {
  /// A position anchor farther than this from its nearest surfel is "on no surfel".
  /// <= 0: 4x the median nearest-neighbour spacing of the model (automatic).
  double max_snap_distance = 0.0;
};

/// Binds every anchor to a surfel of `positions`.
/// @throw Error (BadInput) for an index out of range, a position on no surfel, a texture ID outside 0..7,
///        a uv that is not finite or outside [-kMaxAnchorUv, kMaxAnchorUv]
[[nodiscard]] std::vector<ResolvedAnchor> resolve_anchors(const AnchorSet& anchors,
                                                          const std::vector<Vec3>& positions,
                                                          const AnchorResolveOptions& options = {});

/// Two of the unit vectors `directions` less than 1e-6 radians apart (the lower indices first),
/// if any: anchors at one place on the sphere. O(n log n).
[[nodiscard]] std::optional<std::pair<std::size_t, std::size_t>> coincident_anchor_directions(
    const std::vector<Vec3>& directions);

/// Refuses the anchors of a texture that cannot span a patch, naming them (anchor i is
/// anchors[i], the i-th of the file): two on one surfel, two at one place on the sphere
/// (directions less than 1e-6 radians apart), or all of a texture's on one great circle
/// (within 1e-6 radians of the plane through the centre and the two farthest apart of the
/// first: their triangulation would cover a hemisphere). O(n log n).
/// @param directions the parameterization's unit directions, indexed by surfel
/// @throw Error (BadInput)
void check_anchor_layout(const std::vector<ResolvedAnchor>& anchors, const std::vector<Vec3>& directions);

} // namespace levelset::texturemap
