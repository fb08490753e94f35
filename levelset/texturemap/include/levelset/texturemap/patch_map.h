#pragma once
/// @file patch_map.h
/// @brief Anchored patches mapped along the surface: each texture's patch gets (u, v) from a
/// conformal flattening of the surface itself rather than from the sphere's angles.
///
/// The sphere mode (texture_mapper.h) interpolates the anchors' (u, v) barycentrically in
/// the sphere's directions, and so inherits the sphere map's distortion: where the global map
/// shears or crowds, a circle in the image lands as an ellipse on the surface. The surface
/// mode keeps the global map's word on which surfels belong to the patch (those in an anchor
/// triangle) and replaces their (u, v):
///  1. The patch, a margin of `margin_rings` graph rings round it, and a few rings more are
///     cut out of the model by their sphere directions; their fans and planar surfel graph
///     (surfelgraph/surfel_graph.h) are built, and the graph's triangles over the patch and
///     its margin (none on the cut's rim, so none of the chords closing the cut) are kept.
///  2. Those triangles are flattened by the least-squares conformal map (Lévy et al. 2002),
///     each triangle laid out from the graph's intrinsic edge lengths, two anchors pinned: a
///     sparse symmetric solve (Eigen's LDLT), deterministic at any thread count. The margin
///     keeps the free boundary away from the patch, where it would bend the flattening most.
///  3. Each patch surfel gets the barycentric interpolation of the anchors' (u, v) in the
///     flattened plane, in the anchor triangle containing it there (or, near the patch's
///     border, the one containing it on the sphere, extended affinely). With three anchors on
///     a flat patch the flattening is a similarity, so this is the affine map of their
///     triangle exactly, as in the sphere mode.
///  4. The result must be one-to-one: a graph triangle of the patch whose orientation in
///     (u, v) is opposite to the anchors' triangles' is inverted. Where the surface mode
///     inverts more triangles than the sphere mode, or cannot be built (the patch and its
///     margin close the surface, reach an open border, or leave an anchor out), the patch
///     keeps the sphere mode's (u, v) and the report says why.
///
/// Default: the surface mode. Measured on bent patches (a cylinder, a face's cheek) its angle
/// distortion of the texture mapping is lower than the sphere mode's, by orders of magnitude on
/// a developable patch, and rows and circles keep their shape; on flat patches both give the
/// same affine map, and where the anchors' own layout dominates (a deep eye socket) the two are
/// alike. The sphere mode stays for patches that must continue the default coordinates of their
/// texture without a seam, since the surface mode's patch need not meet them at its border.
///
/// Both modes are measured for every patch (texture_distortion.h), so the stats JSON and the
/// quality report compare them; continuity across the patch border is reported too.

#include "levelset/base/interrupter.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/texturemap/anchors.h"
#include "levelset/texturemap/patch_mode.h"
#include "levelset/texturemap/texture_distortion.h"
#include "levelset/texturemap/texture_mapper.h"

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace levelset::texturemap {

struct PatchMapOptions {
  PatchMap mode = PatchMap::Surface;                                ///< every texture's, unless set below
  std::array<std::optional<PatchMap>, kMaxTextures> per_texture{}; ///< a texture's own choice
  int margin_rings = 3;                                             ///< graph rings flattened round the patch
  std::array<double, kMaxTextures> aspects{1, 1, 1, 1, 1, 1, 1, 1}; ///< image width / height, for the measures
  [[nodiscard]] PatchMap mode_of(int texture) const { return per_texture[std::size_t(texture)].value_or(mode); }
};

/// How (u, v) change between neighbouring surfels (graph edges) of a patch, in texture units.
struct PatchContinuity {
  std::size_t inside_edges = 0; ///< both ends in the patch
  double inside_mean = 0.0, inside_max = 0.0;
  /// One end in the patch, the other outside it with the same texture ID (its default
  /// coordinates): the seam the patch leaves where its texture continues round it.
  std::size_t border_edges = 0;
  double border_mean = 0.0, border_max = 0.0;
  /// |(u, v) of the mode used - the sphere mode's| at the patch's border surfels: how far the
  /// surface mode moves the patch's outline.
  double shift_mean = 0.0, shift_max = 0.0;
};

/// What happened to one texture's patch.
struct PatchReport {
  int texture = 0;
  PatchMap requested = PatchMap::Sphere;
  PatchMap used = PatchMap::Sphere;
  std::string fallback; ///< why the surface mode was not built or not kept ("" if it was, or not asked)
  std::size_t surfels = 0;   ///< in the patch
  std::size_t margin = 0;    ///< flattened round it
  bool surface_built = false; ///< the surface mode's (u, v) exist (and `surface` measures them)
  TextureDistortion sphere;   ///< of the sphere mode's (u, v)
  TextureDistortion surface;  ///< of the surface mode's (u, v)
  PatchContinuity continuity; ///< of the (u, v) used
};

/// The surface mode's (u, v) for the patches that ask for it (and, for the report, for all):
/// `mapping` comes from map_coordinates and is changed in place. One report per texture with
/// anchors, ascending IDs.
/// @throw Error (BadInput) as map_coordinates, Cancelled
[[nodiscard]] std::vector<PatchReport> apply_patch_maps(const std::vector<Vec3>& positions,
                                                        const std::vector<Vec3>& normals,
                                                        const spheremap::Parameterization& param,
                                                        const std::vector<ResolvedAnchor>& anchors,
                                                        const PatchMapOptions& options, SurfelMapping& mapping,
                                                        Interrupter* interrupter = nullptr);

} // namespace levelset::texturemap
