#pragma once
/// @file parameterization.h
/// @brief Global spherical parameterization of a closed genus-0 surfel model.
///
/// Pipeline (see docs/user-guide.md):
///  1. *First evolution* (levelset/evolve_pipeline.h): curvature flow of the model's SDF
///     with surfel tracking until the surface is mean-convex (or star-shaped about its
///     centroid). Its result, the tracked position and normal of every surfel, is a
///     `TrackedSurface`. For an already convex / star-shaped model the identity (the
///     input surfels themselves) is a valid first evolution.
///  2. *Second evolution* to the bounding sphere (`SphereProjection`): every tracked surfel
///     gets a unit direction d_i on the sphere about the centre c.
///  3. Spherical coordinates in a `SphereFrame`: theta in [0, pi] from the pole axis,
///     phi in [0, 2 pi) from the phi = 0 direction, counter-clockwise about the pole;
///     default texture coordinates (u, v) = (theta/pi, phi/(2 pi)) (`UvLayout::ThetaPhi`).
///
/// Everything here is Qt-free and image-free; the Qt viewer calls it directly.
/// Units: positions in model units, angles in radians.

#include "levelset/numerics/grid_geometry.h"
#include "levelset/base/interrupter.h"
#include "levelset/mapping/harmonic_projection.h"
#include "levelset/mapping/hierarchical_embedding.h"
#include "levelset/mapping/tutte_embedding.h"

#include <glm/vec2.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace levelset::mapping {

using Vec2 = glm::dvec2; ///< (theta, phi) or (u, v)

/// The surfels after the first evolution: #S tracked positions and unit outward normals,
/// in the order of the model's surfels.
struct TrackedSurface {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  /// Splat radii (#S), for the surface's SDF in the harmonic projection; empty: estimated
  /// from the neighbour spacing.
  std::vector<double> radii{};
};

/// How the tracked surface is carried onto the bounding sphere.
enum class SphereProjection {
  Radial,   ///< d = normalize(x - c): one-to-one iff star-shaped about c (default)
  RayCast,  ///< d = normalize(x + t n - c) with |x + t n - c| = R (ray along the normal to the bounding sphere)
  Normal,   ///< d = n: constant-speed normal motion run to infinity (the Gauss map); one-to-one iff convex
  Harmonic, ///< along the field lines of a harmonic field out to a sphere (harmonic_projection.h): any shape
  Tutte,    ///< convex-combination embedding of the surfels' neighbour graph (tutte_embedding.h): no level set
  Hierarchical, ///< coarse-to-fine embedding of that graph (hierarchical_embedding.h): thin parts not crowded
};
/// "radial", "raycast", "normal", "harmonic", "tutte", "hierarchical"
[[nodiscard]] std::string_view to_string(SphereProjection p);
[[nodiscard]] SphereProjection projection_from_string(std::string_view); ///< @throw std::invalid_argument
[[nodiscard]] std::string_view display_name(SphereProjection p);          ///< "Radial projection", ...

/// Which angle goes to u.
enum class UvLayout {
  ThetaPhi, ///< (u, v) = (theta/pi, phi/2pi): the method's default
  PhiTheta, ///< (u, v) = (phi/2pi, theta/pi): equirectangular images (longitude across, north at v = 0)
};
[[nodiscard]] std::string_view to_string(UvLayout l);                 ///< "theta-phi", "phi-theta"
[[nodiscard]] UvLayout uv_layout_from_string(std::string_view);       ///< @throw std::invalid_argument

/// Orthonormal frame of the parameter sphere.
struct SphereFrame {
  Vec3 center{0.0};      ///< c, the sphere's centre (default: the surfels' centroid)
  Vec3 pole{0, 0, 1};    ///< theta = 0 direction (unit)
  Vec3 zero{1, 0, 0};    ///< phi = 0 direction (unit, orthogonal to pole)
  double radius = 1.0;   ///< R of the bounding sphere (model units)

  /// Builds a frame from a pole axis and a phi = 0 direction; `zero` is made orthogonal to
  /// `pole` (Gram–Schmidt). @throw std::invalid_argument if either is zero or they are parallel.
  [[nodiscard]] static SphereFrame from_axes(const Vec3& center, const Vec3& pole, const Vec3& zero,
                                             double radius = 1.0);
  /// (theta, phi) of a direction (need not be unit). theta in [0, pi], phi in [0, 2 pi).
  [[nodiscard]] Vec2 angles(const Vec3& direction) const;
  /// Unit direction of (theta, phi): the inverse of angles().
  [[nodiscard]] Vec3 direction(const Vec2& theta_phi) const;
};

/// Options of the second evolution and of the coordinate frame.
struct ParameterizationOptions {
  SphereProjection projection = SphereProjection::Radial;
  std::optional<Vec3> center;          ///< sphere centre; default: centroid of the tracked positions
  Vec3 pole{0, 0, 1};                  ///< theta = 0 axis
  Vec3 zero{1, 0, 0};                  ///< phi = 0 direction
  /// If set, pole = direction (from the centre) of surfel `pole_surfel`, and likewise zero
  /// ("by two surfels"); indices into the tracked surface.
  std::optional<std::size_t> pole_surfel;
  std::optional<std::size_t> zero_surfel;
  UvLayout layout = UvLayout::ThetaPhi;
  HarmonicOptions harmonic; ///< grid and solver of SphereProjection::Harmonic
};

/// The parameterization of one model: a frame and one unit direction per surfel.
struct Parameterization {
  SphereFrame frame;
  SphereProjection projection = SphereProjection::Radial;
  UvLayout layout = UvLayout::ThetaPhi;
  std::vector<Vec3> directions; ///< #S unit vectors d_i (world orientation, about frame.center)

  [[nodiscard]] std::size_t size() const { return directions.size(); }
  /// (theta, phi) of surfel i in the frame.
  [[nodiscard]] Vec2 angles(std::size_t i) const { return frame.angles(directions[i]); }
  /// Default (u, v) of surfel i (layout applied).
  [[nodiscard]] Vec2 default_uv(std::size_t i) const;
};

/// Default (u, v) of (theta, phi) in a layout.
[[nodiscard]] Vec2 default_uv(const Vec2& theta_phi, UvLayout layout);

/// Figures of the projections that report some (each filled by its own projection only).
struct ProjectionStats {
  HarmonicStats harmonic;
  TutteStats tutte;
  HierarchicalStats hierarchical;
};

/// Second evolution + coordinates: maps the tracked surface onto the unit sphere.
/// @param surface  #S tracked positions and normals (the first evolution's output)
/// @throw std::invalid_argument on empty input, mismatched sizes, bad frame or surfel index
/// @throw levelset::Cancelled if `interrupter` asks to stop
/// @param stats  figures of the harmonic and Tutte projections (may be null)
/// @param fans   the surface's fans for the Tutte and hierarchical projections (built from `surface` if null)
[[nodiscard]] Parameterization parameterize(const TrackedSurface& surface,
                                            const ParameterizationOptions& options = {},
                                            Interrupter* interrupter = nullptr,
                                            ProjectionStats* stats = nullptr,
                                            const SurfaceFans* fans = nullptr);

/// Star-shapedness of a surface about c: the fraction of surfels with n . (x - c) > 0.
/// 1.0 means radial projection is one-to-one (for a closed surface).
[[nodiscard]] double star_shaped_fraction(const TrackedSurface& surface, const Vec3& center);

/// Centroid of a point set. @throw std::invalid_argument if empty.
[[nodiscard]] Vec3 centroid(const std::vector<Vec3>& points);

} // namespace levelset::mapping
