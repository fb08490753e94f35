#pragma once
/// @file surfel_model.h
/// @brief Bridge between SFL scenes (libsfl) and the flat surfel arrays the mapping works
/// on, and the SFL extensions surfeltex writes.
///
/// All surfels of the default resolution of every surfel set, in set order, in world
/// coordinates (set transform applied; normals with its inverse transpose), form one
/// model of #S surfels. Results are written back to the same places.
///
/// SFL extensions (documented in docs/user-guide.md):
///  - NORMAL_INFO_THETA_PHI (property bit 35, 2 x f32 per surfel): the surfel's direction on
///    the parameter sphere as (theta, phi) in radians in the *world frame* (theta from +Z,
///    phi from +X towards +Y). Written by `parameterize`, reused by every later mapping.
///  - TEXTURE_UV: the mapped (u, v) (v = 0 is the top image row).
///  - DIFFUSE_COLOR: the looked-up colour (RGB; an existing colour model is kept).
///  - FLAGS bits 28-30: the surfel's texture ID (0-7); bit 31: set when surfeltex mapped the
///    surfel. Bits 0-27 are kept as they were.

#include "levelset/mapping/parameterization.h"
#include "levelset/mapping/texture_mapper.h"

#include <sfl/scene.h>

#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace levelset::mapping {

inline constexpr unsigned kFlagsTextureShift = 28;          ///< FLAGS bits 28-30: texture ID
inline constexpr std::uint32_t kFlagsTextureMask = 0x7u << kFlagsTextureShift;
inline constexpr std::uint32_t kFlagsMapped = 1u << 31;    ///< FLAGS bit 31: mapped by surfeltex

/// Flat surfel arrays of a model (#S each; colours empty when the model has none).
struct SurfelModel {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;          ///< unit, outward
  std::vector<double> radii;          ///< splat radius (estimated from spacing if absent)
  std::vector<glm::dvec3> colours;    ///< sRGB in [0, 1], or empty
  [[nodiscard]] std::size_t size() const { return positions.size(); }
};

/// The surfels of a scene. @throw std::invalid_argument if the scene has no surfels or
/// lacks positions or normals.
[[nodiscard]] SurfelModel surfels_from_scene(const sfl::Scene& scene);

/// A one-set scene storing positions, normals, radii (and RGB colours if present).
[[nodiscard]] sfl::Scene scene_from_surfels(const SurfelModel& model, const std::string& title = "surfeltex");

/// Reads an ASCII `.xyzn` file: `x y z nx ny nz [radius [r g b]]` per line (colours 0..255).
/// Missing radii are estimated (0.8 x distance to the 8th neighbour).
/// @throw std::runtime_error naming the file and line
[[nodiscard]] SurfelModel read_xyzn(const std::string& path);

/// 0.8 x distance to the k-th nearest other surfel, for every surfel.
[[nodiscard]] std::vector<double> estimate_radii(const std::vector<Vec3>& positions, int k = 8);

/// Writes the parameterization into the scene (NORMAL_INFO_THETA_PHI, world frame).
/// @throw std::invalid_argument if its size differs from the scene's surfel count
void store_parameterization(sfl::Scene& scene, const Parameterization& param);

/// The directions rounded to what the scene stores (theta and phi as floats, about 1e-7 rad),
/// so that the run which computes a parameterization measures and maps the same one as every
/// later run that reads it back (a limb crowded below that precision collapses in both).
void round_to_stored(Parameterization& param);

/// True if every set's default resolution has NORMAL_INFO_THETA_PHI.
[[nodiscard]] bool has_parameterization(const sfl::Scene& scene);

/// The stored directions, with the coordinate frame / layout of `frame_options`
/// (pole, zero, layout; `center` defaults to the centroid of `model`).
/// @throw std::invalid_argument if the scene has no stored parameterization
[[nodiscard]] Parameterization load_parameterization(const sfl::Scene& scene, const SurfelModel& model,
                                                     const ParameterizationOptions& frame_options = {});

/// Writes TEXTURE_UV, DIFFUSE_COLOR and FLAGS (texture ID bits) into the scene.
/// @throw std::invalid_argument on size mismatch
void store_mapping(sfl::Scene& scene, const SurfelMapping& mapping, const std::vector<glm::dvec3>& colours);

} // namespace levelset::mapping
