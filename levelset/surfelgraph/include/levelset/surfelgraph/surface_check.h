#pragma once
/// @file surface_check.h
/// @brief Is the model one closed genus-0 surface, the only kind the sphere map can map one
/// to one? Components, handles and holes counted on the surfel graph the embeddings use.
///
/// The Euler characteristic V - E + F of the surfels' rotation system is no reliable genus on
/// real scans: wherever neighbouring fans disagree (sharp ridges, thin parts, noise of a
/// fraction of the spacing) the local triangulation has small spurious handles and open
/// sides. So the check counts what the planar graph's repair finds and classifies it by
/// size, which noise does not reach:
/// - components: parts of the fan graph (surfels joined by fan edges) of at least
///   `min_component_fraction` of the surfels; smaller parts are stray surfels (outliers of a
///   scan), reported but not refused;
/// - handles: the handle cuts of planar_surfel_graph() (step 5) whose non-separating cycle
///   crosses at least `min_handle_cycle` edges; a noise handle closes within one or two
///   faces, a true one runs round a tube;
/// - holes: faces of the rotation system (before its handle cuts) round a hole's whole rim:
///   at least `min_hole_sides` sides, round (`min_hole_roundness`, not a slit along a
///   crease), and most of the rim's surfels with an open fan side (`min_hole_open_rim`: a
///   rim surfel has no neighbours on the hole's side, where the fans of a closed surface's
///   crease still see the other side), and the surface bending away round it (the rim's
///   normals lean from the rim polygon's normal, mean |cos| <= `max_hole_rim_facing`): a gap
///   in the sampling of a smooth surface looks like a small hole, but the surface spans its
///   rim, whose normals then stand on the rim polygon;
/// - degenerate samplings: fewer than `min_surfels` surfels, or all on a line or a plane.
///
/// What it guarantees: a model refused has that many components, handles or holes at the
/// scale of the thresholds (a handle or hole at least that many surfel spacings round). What
/// it misses: handles and holes smaller than that, and parts close enough that their fans
/// join (two spheres touching); those still map, with the folds the quality report counts.
#include "levelset/base/interrupter.h"
#include "levelset/base/vec.h"
#include "levelset/surfelgraph/fans.h"
#include "levelset/surfelgraph/surfel_graph.h"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace levelset::surfelgraph {

struct SurfaceCheckOptions {
  std::size_t min_surfels = 16;         ///< fewer cannot sample a closed surface
  double min_component_fraction = 0.01; ///< smaller parts of the fan graph are stray surfels
  std::size_t min_handle_cycle = 8;     ///< edges a handle's shortest non-separating cycle crosses
  std::size_t min_hole_sides = 12;      ///< sides of a face that is a hole
  double min_hole_roundness = 0.3;      ///< FacePolygon::roundness of a hole (a circle's rim: 1)
  double min_hole_open_rim = 0.5;       ///< fraction of a hole's rim surfels whose fan has an open side
  double max_hole_rim_facing = 0.5;     ///< mean |cos| of a hole's rim normals to the rim polygon's normal
};

/// How many surfels span how many dimensions: all on one spot, a line, a plane, or a volume.
enum class Spread { Point, Line, Plane, Volume };

struct SurfaceCheck {
  std::size_t surfels = 0;
  Spread spread = Spread::Volume;
  std::size_t components = 0;    ///< parts of at least min_component_fraction of the surfels
  std::size_t stray_surfels = 0; ///< in smaller parts (not refused)
  std::size_t handles = 0;       ///< the genus found (counted on a model of one component only)
  std::size_t holes = 0;
  std::size_t boundary_edges = 0;       ///< the holes' sides
  std::size_t small_handles = 0;        ///< cut handles below the threshold (sampling noise)
  std::size_t min_surfels = 0;          ///< the threshold the model was checked against

  [[nodiscard]] bool too_few() const { return surfels < min_surfels; }
  [[nodiscard]] bool closed_genus0() const {
    return !too_few() && spread == Spread::Volume && components == 1 && handles == 0 && holes == 0;
  }
  /// What was found, e.g. "2 components", "genus 1", "open: 34 boundary edges in 1 hole",
  /// "3 surfels: too few (at least 16)", "all surfels on a line"; "one closed genus-0 surface"
  /// if it is one.
  [[nodiscard]] std::string summary() const;
};

/// Checks the model sampled by `fans` (of `positions`, `normals`). Builds the planar surfel
/// graph when the model has one component (its cost: the graph embeddings'); when that graph
/// spans every surfel (no stray ones), it is left in `whole_graph` (if given) for the
/// embeddings to reuse. @throw Cancelled
[[nodiscard]] SurfaceCheck check_surface(const SurfaceFans& fans, const std::vector<Vec3>& positions,
                                         const std::vector<Vec3>& normals, const SurfaceCheckOptions& options = {},
                                         Interrupter* interrupter = nullptr,
                                         std::optional<PlanarSurfelGraph>* whole_graph = nullptr);

} // namespace levelset::surfelgraph
