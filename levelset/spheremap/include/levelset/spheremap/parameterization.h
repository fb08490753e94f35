#pragma once
/// @file parameterization.h
/// @brief Global spherical parameterization of a closed genus-0 surfel model.
///
/// Pipeline (see docs/parameterize.md):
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

#include "levelset/base/enum_names.h"
#include "levelset/base/vec.h"
#include "levelset/base/interrupter.h"
#include "levelset/spheremap/automatic_frame.h"
#include "levelset/spheremap/harmonic_projection.h"
#include "levelset/spheremap/hierarchical_embedding.h"
#include "levelset/spheremap/tutte_embedding.h"

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace levelset::spheremap {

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
/// Every projection with its spelling ("radial", "raycast", "normal", "harmonic", "tutte",
/// "hierarchical") and description, in this order.
[[nodiscard]] std::span<const EnumName<SphereProjection>> projection_names();
[[nodiscard]] std::string_view to_string(SphereProjection p);
[[nodiscard]] SphereProjection projection_from_string(std::string_view); ///< @throw Error (Usage)
[[nodiscard]] std::string_view description(SphereProjection p);

/// Which angle goes to u.
enum class UvLayout {
  ThetaPhi, ///< (u, v) = (theta/pi, phi/2pi): the method's default
  PhiTheta, ///< (u, v) = (phi/2pi, theta/pi): equirectangular images (longitude across, north at v = 0)
};
/// "theta-phi", "phi-theta".
[[nodiscard]] std::span<const EnumName<UvLayout>> uv_layout_names();
[[nodiscard]] std::string_view to_string(UvLayout l);
[[nodiscard]] UvLayout uv_layout_from_string(std::string_view); ///< @throw Error (Usage)
[[nodiscard]] std::string_view description(UvLayout l);

/// Orthonormal frame of the parameter sphere.
struct SphereFrame {
  Vec3 center{0.0};      ///< c, the sphere's centre (default: the surfels' centroid)
  Vec3 pole{0, 0, 1};    ///< theta = 0 direction (unit)
  Vec3 zero{1, 0, 0};    ///< phi = 0 direction (unit, orthogonal to pole)
  double radius = 1.0;   ///< R of the bounding sphere (model units)

  /// Builds a frame from a pole axis and a phi = 0 direction; `zero` is made orthogonal to
  /// `pole` (Gram–Schmidt). @throw Error (Usage) if either is zero or they are parallel.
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
  /// theta = 0 axis; unset: automatic_pole() of the model (automatic_frame.h)
  std::optional<Vec3> pole;
  /// phi = 0 direction; unset: automatic_zero() of the pole axis
  std::optional<Vec3> zero;
  /// If set, pole = direction (from the centre) of surfel `pole_surfel`, and likewise zero
  /// ("by two surfels"); indices into the tracked surface. They win over `pole` and `zero`.
  std::optional<std::size_t> pole_surfel;
  std::optional<std::size_t> zero_surfel;
  UvLayout layout = UvLayout::ThetaPhi;
  HarmonicOptions harmonic; ///< grid and solver of SphereProjection::Harmonic

  /// Neither an axis nor a surfel sets the pole / the phi = 0 direction: it is chosen automatically.
  [[nodiscard]] bool pole_automatic() const { return !pole && !pole_surfel; }
  [[nodiscard]] bool zero_automatic() const { return !zero && !zero_surfel; }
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
///                 (an automatic pole is that of these positions and radii; parameterize_model()
///                 sets it from the input model)
/// @throw Error (Usage) on empty input, mismatched sizes, bad frame or surfel index
/// @throw levelset::Cancelled if `interrupter` asks to stop
/// @param stats  figures of the harmonic and Tutte projections (may be null)
/// @param fans   the surface's fans for the Tutte and hierarchical projections (built from `surface` if null)
/// @param graph  the planar surfel graph of those fans, if built already (used only with `fans`)
[[nodiscard]] Parameterization parameterize(const TrackedSurface& surface,
                                            const ParameterizationOptions& options = {},
                                            Interrupter* interrupter = nullptr,
                                            ProjectionStats* stats = nullptr,
                                            const surfelgraph::SurfaceFans* fans = nullptr,
                                            const surfelgraph::PlanarSurfelGraph* graph = nullptr);

/// The parameterization given by directions computed earlier (e.g. read back from a file:
/// surfels::stored_directions()), in the frame of `options`: centre (default: the centroid of
/// `positions`), pole and phi = 0 direction (a pole or zero surfel names its direction; an
/// automatic pole is that of `positions` and `radii`, as parameterize_model() chose it), layout.
/// @throw Error (BadInput) if the sizes differ or a surfel index is out of range
[[nodiscard]] Parameterization parameterization_from_directions(std::vector<Vec3> directions,
                                                                const std::vector<Vec3>& positions,
                                                                const ParameterizationOptions& options = {},
                                                                std::span<const double> radii = {});

/// Star-shapedness of a surface about c: the fraction of surfels with n . (x - c) > 0.
/// 1.0 means radial projection is one-to-one (for a closed surface).
[[nodiscard]] double star_shaped_fraction(const TrackedSurface& surface, const Vec3& center);

/// Centroid of a point set. @throw Error (Usage) if empty.
[[nodiscard]] Vec3 centroid(const std::vector<Vec3>& points);

} // namespace levelset::spheremap
