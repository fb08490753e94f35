#pragma once
/// @file surfel_sdf.h
/// @brief Signed distance to the surface sampled by oriented surfels (an SdfSource).
///
/// Magnitude: distance to the nearest surfel disc among the k nearest surfel centres,
/// each disc centred at x_i with normal n_i and radius `disc_scale x r_i` (a smaller disc
/// than the splat keeps the zero set close to the curved surface: a tangent disc of radius
/// rho stands off a surface of curvature radius R by rho^2 / 2R at its rim).
/// Sign: the side of the nearest surfel's osculating sphere (tangent plane corrected by a
/// curvature estimate from the neighbours' heights) when p lies near its normal line,
/// else a vote over the k neighbours, sum_i cos(n_i, p - x_i) / |p - x_i|^2. Normals that
/// disagree with their same-sheet neighbours are flipped once at construction, so a few
/// flipped normals do not flip the sign, and noisy normals move the zero set only a little.
/// Negative inside. At every surfel centre the value is exactly 0.

#include "levelset/surfels/neighbor_query.h"
#include "levelset/numerics/sdf_source.h"

#include <span>
#include <vector>

namespace levelset::numerics {

struct SurfelSdfOptions {
  /// Neighbours consulted for the distance and the sign vote.
  int neighbors = 8;
  /// Disc radius used for the distance, as a fraction of each surfel's radius.
  double disc_scale = 0.5;
  /// Flip normals that disagree with their same-sheet neighbours (see repaired_normals()).
  bool repair_orientation = true;
};

class SurfelSdf final : public SdfSource {
public:
  /// Copies the surfels. @param normals unit outward normals (normalised here; zero
  /// normals are rejected); @param radii splat radii > 0.
  /// @throw levelset::Error (Usage) on empty input, size mismatch, zero normal, bad radius.
  SurfelSdf(std::span<const Vec3> positions, std::span<const Vec3> normals,
            std::span<const double> radii, const SurfelSdfOptions& options = {});

  [[nodiscard]] const std::vector<Vec3>& seed_points() const override { return positions_; }
  [[nodiscard]] double signed_distance(const Vec3& p) const override;
  /// Unsigned distance only (no sign vote).
  [[nodiscard]] double unsigned_distance(const Vec3& p) const;

  [[nodiscard]] const std::vector<Vec3>& positions() const { return positions_; }
  [[nodiscard]] const std::vector<Vec3>& normals() const { return normals_; }
  [[nodiscard]] const std::vector<double>& radii() const { return radii_; }
  [[nodiscard]] const surfels::NeighborQuery& neighbors() const { return query_; }
  /// Number of input normals flipped by the orientation repair.
  [[nodiscard]] std::size_t repaired_normals() const { return repaired_; }

private:
  double evaluate(const Vec3& p, bool with_sign) const;
  void repair_orientation();
  void estimate_curvature();

  std::vector<Vec3> positions_;
  std::vector<Vec3> normals_;
  std::vector<double> radii_;
  std::vector<double> curvature_; ///< per-surfel mean normal curvature estimate (sign test)
  SurfelSdfOptions options_;
  surfels::NeighborQuery query_;
  std::size_t repaired_ = 0;
};

} // namespace levelset::numerics
