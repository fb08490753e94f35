#pragma once
/// @file surfel_table.h
/// @brief Every per-surfel field surfeltex exports, one array per field, with the values the
/// SFL scene holds: what the PLY writer writes, the PLY reader gives back and the Python
/// module shows as numpy arrays.
///
/// Positions, normals and radii are the stored floats of a set without a transform (so float
/// keeps them exactly); a set with a transform gives world coordinates in double precision
/// and sets `double_precision`. Colours are the stored bytes, the parameterization the stored
/// (theta, phi) floats, the flags the stored words (texture ID in bits 28-30, sfl_bridge.h).

#include "levelset/base/vec.h"
#include "levelset/surfels/model.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace levelset::surfels {

struct SurfelTable {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<double> radii;
  std::vector<std::array<std::uint8_t, 4>> colours; ///< RGBA bytes, or empty
  std::vector<Vec2> uvs;                            ///< texture (u, v), or empty
  std::vector<Vec2> theta_phi;                      ///< the stored parameterization (radians), or empty
  std::vector<std::uint32_t> flags;                 ///< SFL FLAGS words, or empty
  std::vector<std::string> textures;                ///< texture file name per ID ("" where none)
  bool double_precision = false; ///< positions, normals or radii need more than float

  [[nodiscard]] std::size_t size() const { return positions.size(); }
  /// @throw Error (BadInput) unless normals and radii have size() entries and every optional
  ///        field none or size()
  void validate() const;
};

/// The fields of a loaded model (its scene's stored values; radii the cloud's where the
/// scene stores none).
[[nodiscard]] SurfelTable table_from_model(const LoadedModel& model);

/// A one-set model storing exactly the table's fields (colours as RGB, or RGBA when an alpha
/// is not 255), its cloud through cloud_from_scene(). @param title the scene's title
/// @throw Error (BadInput) if the table's arrays differ in size or a value is not finite
[[nodiscard]] LoadedModel model_from_table(const SurfelTable& table, const std::string& title);

} // namespace levelset::surfels
