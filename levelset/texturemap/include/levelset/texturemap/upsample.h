#pragma once
/// @file upsample.h
/// @brief Texture detail into the surfels themselves (`surfeltex map --upsample`): where one
/// surfel covers more than about one texel of its texture, surfels are inserted around it, so
/// a renderer that draws one colour per surfel (Pointshop3D) shows the texture at its
/// resolution.
///
/// Each original surfel i owns the part of the surface nearer to it than to its neighbours
/// (its Voronoi cell), so the cells tile the surface once: no gap, no second layer. The
/// inserted surfels of a cell sit on a square grid of spacing s_i in i's tangent plane, lifted
/// onto a quadric height fit of i's neighbours (least squares through i, over the neighbours
/// whose normals are within about 25 degrees); at a crease, where too few are, they stay on i's
/// own splat, which is what a render shows there, and on a spike's tip, with too few neighbours
/// on its side at all, none are inserted. Their normal is the fit's, their radius 0.75 s_i (a
/// disc of at least s / sqrt 2 covers its grid square), their sphere direction and anchored
/// texture coordinates are interpolated linearly over the neighbours (default coordinates
/// follow from the direction, so the phi seam needs no care), their colour is looked up in the
/// texture with their own footprint.
///
/// The originals keep every value, their large splats included. A depth-tested renderer would
/// draw those flat splats in front of the finer surfels wherever the surface curves away
/// below them, so each inserted surfel is moved along its normal just onto the outer envelope
/// of the original splats it overlaps (on a flat part: a hundredth of its spacing above the
/// plane). Where that move would exceed a tenth of the originals' spacing (along sharp creases)
/// the surfel is left out and the original splats show, so the silhouette and the covered
/// pixels stay those of the original model.
///
/// Spacing: `auto` makes s_i one texel along the coarser texture direction (texels per length
/// from the surfels' |d(u,v)/dx|, see texture_footprints); a FACTOR makes s_i the surfel
/// spacing (median distance to the 6 nearest neighbours) / FACTOR, never finer than a texel.
/// A surfel gets inserted surfels only where its spacing is at least 1.5 s_i. The budget
/// `max_surfels` counts originals plus inserted surfels: `auto` widens every s_i by one common
/// factor until the result fits (and reports it); a FACTOR that does not fit is refused.
/// Results do not depend on the thread count.

#include "levelset/base/interrupter.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/surfels/cloud.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/texturemap/texture_mapper.h"
#include "levelset/texturemap/textures.h"

#include <cstddef>
#include <optional>
#include <string_view>

namespace levelset::texturemap {

/// Default budget of an upsampled model: originals plus inserted surfels.
inline constexpr std::size_t kDefaultMaxUpsampledSurfels = 4'000'000;
/// Largest FACTOR of `--upsample FACTOR` (about FACTOR^2 surfels per original).
inline constexpr double kMaxUpsampleFactor = 32.0;

struct UpsampleOptions {
  /// Linear refinement in (1, kMaxUpsampleFactor]; none: `auto` (one texel per inserted surfel).
  std::optional<double> factor;
  std::size_t max_surfels = kDefaultMaxUpsampledSurfels; ///< originals + inserted
};

/// "auto" (none) or a FACTOR in (1, kMaxUpsampleFactor], as given to `--upsample`.
/// @throw Error (Usage) for anything else (0, 1, nan, inf, above the maximum, not a number)
[[nodiscard]] std::optional<double> parse_upsample_factor(std::string_view text);

struct UpsampleResult {
  surfels::InsertedSurfels inserted; ///< flags: kFlagsInserted | kFlagsMapped | texture ID
  std::size_t refined = 0;           ///< originals that got inserted surfels
  /// Common widening of the spacing the budget forced on `auto` (1: none, then capped is false;
  /// infinite when the originals alone fill the budget).
  double spacing_scale = 1.0;
  bool capped = false;
  /// Median over the refined originals of texels per surfel spacing before, and per inserted
  /// spacing after (about 1 for auto without the cap).
  double texels_before = 0.0, texels_after = 0.0;
};

/// Surfels to insert (see the file comment) for a mapped cloud; nothing for surfels whose
/// texture is not loaded.
/// @param mapping the cloud's mapping (map_textures), in the cloud's order
/// @throw Error (BadInput) for a FACTOR whose result on this model exceeds the budget, from the
///        texture lookups; (Usage) for arrays of other sizes; Cancelled
[[nodiscard]] UpsampleResult upsample_surfels(const surfels::SurfelCloud& cloud,
                                              const spheremap::Parameterization& param,
                                              const SurfelMapping& mapping, const TextureSet& textures,
                                              const UpsampleOptions& options = {},
                                              Interrupter* interrupter = nullptr);

} // namespace levelset::texturemap
