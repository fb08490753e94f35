#pragma once
/// @file stats_json.h
/// @brief The one JSON writer of the pipeline's figures (`--stats FILE.json` of every
/// `surfeltex` command): each stage reports plain structs, written here.

#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/texturemap/map.h"
#include "levelset/texturemap/textures.h"
#include "levelset/texturemap/upsample.h"

#include <nlohmann/json_fwd.hpp>

namespace levelset::texturemap {

/// The first evolution, the projection kept, the fallbacks tried and the repair.
[[nodiscard]] nlohmann::json to_json(const spheremap::ModelParameterization& result, std::size_t surfels,
                                     bool repaired);
/// mapped, folded, coincident and, with a mesh, flips and distortion.
[[nodiscard]] nlohmann::json to_json(const spheremap::QualityReport& quality);
/// What the surface check found: closed_genus0, summary, components, genus, holes, ...
[[nodiscard]] nlohmann::json to_json(const surfelgraph::SurfaceCheck& check);
/// Anchors, surfels in anchor triangles and per texture, the texture files, the patches.
[[nodiscard]] nlohmann::json to_json(const MapResult& result, const TextureSet& textures);
/// A texture mapping's distortion: triangles, inverted, angle and area distortion.
[[nodiscard]] nlohmann::json to_json(const TextureDistortion& distortion);
/// A patch's map: requested and used mode, why it fell back, both modes' distortion, continuity.
[[nodiscard]] nlohmann::json to_json(const PatchReport& report);
/// Surfels inserted by upsample_surfels, the originals refined, texels per spacing before and
/// after, whether the budget capped the spacing and by what factor.
[[nodiscard]] nlohmann::json to_json(const UpsampleResult& result);
/// Figures of an evolution run (`surfeltex evolve`).
[[nodiscard]] nlohmann::json to_json(const numerics::EvolveStats& stats);

} // namespace levelset::texturemap
