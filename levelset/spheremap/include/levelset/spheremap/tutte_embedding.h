#pragma once
/// @file tutte_embedding.h
/// @brief A spherical map of the surfels straight from their neighbour graph, with no level set:
/// the convex-combination (Tutte) embedding of a planar graph of the surfels, lifted to the sphere.
///
/// 1. Graph (levelset/surfelgraph/surfel_graph.h): the surface fans (fans.h), their
///    edges kept shortest first unless they cross a shorter one, rings sorted about the
///    normals, edges that lie twice on one face of that rotation system dropped and rings
///    that pinch a face reordered; the handles left then cut along shortest non-separating
///    cycles of faces, and every face triangulated. Its edges are then flipped to the
///    diagonals that fit the surfel normals (so sharp bends are not chamfered) and to the
///    intrinsic Delaunay triangulation of that surface (so no cotangent weight is negative).
///    `faces` in the stats tells how planar it came out: surfels - edges + faces = 2 for a
///    sphere's rotation system.
/// 2. Plane: the surfel nearest the centre whose ring closes is sent to infinity, its ring is
///    fixed on the unit circle, and every other surfel is the weighted mean of its ring, one
///    sparse LU solve (Eigen) for both coordinates (Tutte 1963; Floater 2003 "Mean value
///    coordinates"). On a planar 3-connected graph with positive weights this is an
///    embedding, whatever the shape. The cotangent weights (raised to 0.01 where negative)
///    come nearest to conformal; the mean value weights are kept instead where they fold
///    fewer consensus triangles (where the cotangent map crowds a long part below rounding).
/// 3. Sphere: inverse stereographic projection (the removed surfel at the north pole), Möbius
///    balancing (conformal "boosts", which keep the embedding, until the directions' centroid
///    is the centre) against the crowding of the far side, and the rotation that best matches
///    the radial directions normalize(x - c) (Kabsch), so the user's pole axis and phi = 0
///    direction keep their place on the model.
///
/// Long thin parts are crowded as in any conformal-like map: their size on the sphere falls
/// exponentially with their length, down to below the precision of the stored float angles,
/// where surfels then share a direction. So this is the pipeline's first fallback, not its
/// default: where it does not crowd, it maps shapes on which the flow's map folds.

#include "levelset/base/vec.h"
#include "levelset/base/interrupter.h"
#include "levelset/surfelgraph/fans.h"
#include "levelset/surfelgraph/surfel_graph.h"

#include <cstddef>
#include <vector>

namespace levelset::spheremap {

struct TutteStats {
  std::size_t pole = 0;              ///< surfel sent to the north pole before the balancing
  std::size_t unknowns = 0;          ///< surfels solved for (all but the pole and its ring)
  std::size_t candidate_edges = 0;   ///< distinct edges of the fans
  std::size_t crossing_edges = 0;    ///< of them, dropped for crossing a shorter one
  std::size_t twisted_edges = 0;     ///< dropped for lying on one face on both sides (a handle)
  std::size_t reordered_rings = 0;   ///< rings reordered where a face passed their surfel twice
  std::size_t handle_cuts = 0;       ///< handles left after that, cut along a shortest non-separating cycle of faces
  std::size_t cut_edges = 0;         ///< edges those cuts removed
  std::size_t chords = 0;            ///< edges added to triangulate the faces of more than three sides
  std::size_t normal_flips = 0;      ///< edges flipped to the other diagonal, which fits the surfel normals better
  std::size_t delaunay_flips = 0;    ///< then flipped intrinsically to the Delaunay triangulation of that surface
  std::size_t edges = 0;             ///< edges of the planar graph
  std::size_t faces = 0;             ///< faces of its rings' rotation system (a sphere's: surfels - edges + faces = 2)
  std::size_t unreachable = 0;       ///< surfels with no path to the fixed ring (left at the plane's origin)
  bool cotangent = true;             ///< the cotangent weights' map was kept (else the mean value weights')
  std::size_t folded_cotangent = 0;  ///< consensus triangles negative in the cotangent weights' map
  std::size_t folded_mean_value = 0; ///< the same for the mean value weights (tried only if the former folds)
  int balance_iterations = 0;        ///< Möbius boosts
  double centroid_offset = 0.0;      ///< |mean direction| after the balancing
  double seconds_graph = 0.0;
  double seconds_solve = 0.0;
  double seconds_balance = 0.0;
};

/// Unit sphere directions of the surfels. @param center the sphere's centre (for the final
/// rotation only). The graph starts from the surfels' fans, built with FanOptions' defaults
/// (k from 16, growing to 64 where the sampling is anisotropic, as at the poles of a
/// latitude-longitude sampling).
/// @throw Error (Usage) on mismatched sizes or fewer than 4 surfels,
/// (Internal) if the linear system cannot be factored, levelset::Cancelled
[[nodiscard]] std::vector<Vec3> tutte_directions(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                                 const Vec3& center, Interrupter* interrupter = nullptr,
                                                 TutteStats* stats = nullptr);

/// The same from fans built already (build_surface_fans of these positions and normals) and,
/// if not null, their planar surfel graph built already (planar_surfel_graph of the same).
[[nodiscard]] std::vector<Vec3> tutte_directions(const surfelgraph::SurfaceFans& fans, const std::vector<Vec3>& positions,
                                                 const std::vector<Vec3>& normals, const Vec3& center,
                                                 Interrupter* interrupter = nullptr, TutteStats* stats = nullptr,
                                                 const surfelgraph::PlanarSurfelGraph* graph = nullptr);

} // namespace levelset::spheremap
