#pragma once
/// @file surfel_graph.h
/// @brief A planar neighbour graph of the surfels, built from their surface fans, with a
/// rotation system (every ring in counter-clockwise order seen from outside) that is a
/// sphere's wherever the sampling allows: what the graph embeddings map to the sphere.
#include "levelset/base/vec.h"
#include "levelset/base/interrupter.h"
#include "levelset/surfelgraph/fans.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace levelset::surfelgraph {

/// Rings in CSR layout, with two sets of positive weights summing to 1 over each ring. An edge
/// made by an intrinsic flip (step 8) is no chord of the surfels but a path over the surface.
struct SurfelGraph {
  std::vector<std::uint32_t> offsets{0}, members;
  std::vector<double> weights;           ///< Floater's mean value weights
  std::vector<double> cotangent_weights; ///< (cot a + cot b) / 2 of the angles facing the edge, at least 0.01
  std::vector<double> lengths;           ///< intrinsic length of the edge (a chord, or a path over the surface)
  [[nodiscard]] std::size_t size() const { return offsets.size() - 1; }
  [[nodiscard]] std::uint32_t degree(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
};

/// A face of the rotation system as a polygon in space.
struct FacePolygon {
  std::uint32_t sides = 0;
  /// 4 pi |vector area| / perimeter^2: 1 for a planar circle's rim, near 0 for a slit that
  /// runs along a crease and back.
  double roundness = 0.0;
  Vec3 normal{0.0};               ///< unit vector area (0 for a slit)
  std::vector<std::uint32_t> rim; ///< the surfels round it (a surfel passed twice, twice)
};

struct SurfelGraphStats {
  std::size_t candidate_edges = 0; ///< distinct edges of the fans
  std::size_t crossing_edges = 0;  ///< dropped for crossing a shorter edge
  std::size_t twisted_edges = 0;   ///< dropped for lying twice on one face of the rotation system
  std::size_t reordered_rings = 0; ///< rings reordered where a face passed their surfel twice
  std::size_t handle_cuts = 0;     ///< handles cut along a shortest non-separating cycle of faces (step 5)
  std::size_t cut_edges = 0;       ///< edges those cuts removed
  std::vector<std::uint32_t> cut_lengths; ///< edges of each cut's cycle, in cutting order
  /// Every face of more than three sides before step 5 (a hole in the surface is one such
  /// face, its rim all the way round; a cut handle's two sides are not), most sides first.
  std::vector<FacePolygon> polygons;
  std::size_t chords = 0;          ///< edges added to triangulate the faces of more than three sides (step 6)
  std::size_t normal_flips = 0;    ///< edges flipped to the diagonal that fits the normals better (step 7)
  std::size_t delaunay_flips = 0;  ///< intrinsic flips to the Delaunay triangulation (step 8)
  std::size_t edges = 0;
  std::size_t faces = 0;           ///< a sphere's rotation system has surfels - edges + faces = 2
};

/// 1. Every fan edge, shortest first, is kept unless it crosses an edge kept before it, in
///    the tangent plane of its midpoint (the fans are not planar where neighbouring fans
///    disagree: both diagonals of a quad, each in some fan).
/// 2. Each ring is sorted by angle about the surfel's normal: a rotation system.
/// 3. Where a ring's order is wrong (normals off, a thin part seen edge-on) the rotation
///    system gets a handle, and some edge then lies on the same face on both of its sides;
///    removing it splits that face and removes the handle (Euler: V - E + F rises by 2).
///    The longest such edge of each face goes, until none is left.
/// 4. A ring in the wrong angular order (the neighbourhood is no graph over the tangent
///    plane) pinches a face, which then passes the surfel twice; such rings are reordered
///    where that makes more faces.
/// 5. Handles the local steps leave are cut along the shortest non-separating cycle of
///    faces, one at a time: its edges go, its faces merge into an annulus whose two sides
///    become two faces (V - E + F rises by 2). Found by breadth-first search over the faces
///    from every face; tree-cotree Z2 homology tells the cycles that separate (no gain) from
///    those that do not.
/// 6. Faces of more than three sides are triangulated (shortest chord first, chords across a
///    thin part last), so the graph is 3-connected as Tutte's theorem needs.
/// 7. Where the surface bends sharply (a ridge, a horn, a hoof's rim) the shortest edges cut
///    across the bend, and the triangles they make chamfer it. The chamfers make false cone
///    points: the angles about a surfel on the ridge sum to much less than 2 pi, and the
///    embedding's flattening opens each angle there, until an obtuse triangle of a mesh that
///    runs along the ridge (as a mesh of the model does) passes pi and flips. So each edge is
///    flipped to the other diagonal of its two triangles where the pair then fits the surfel
///    normals better (a data-dependent triangulation, Dyn, Levin & Rippa 1990), never to a
///    double edge or below 4 neighbours.
/// 8. Those triangles are long and thin, whose cotangent weights are negative (the embedding
///    would have to raise them). The surface they make is kept, and its intrinsic Delaunay
///    triangulation is found by flips whose new edges run across the unfolded pair of
///    triangles (Bobenko & Springborn 2007): every cotangent weight is then >= 0. Steps 7 and
///    8 together keep the embedding from flipping the triangles along ridges without the
///    angle distortion step 7 alone brings.
/// 9. Floater's mean value weights on each ring and the cotangent weights of the ring's
///    triangles (the discrete conformal ones), both from the intrinsic side lengths; the
///    cotangent weights raised to 0.01 where a skipped flip leaves them smaller (Tutte's
///    theorem wants positive weights). The cotangent weights' map distorts angles several
///    times less than the mean value weights'.
/// A planar surfel graph with the figures of its construction: built once per model, shared by
/// the surface check and the graph embeddings.
struct PlanarSurfelGraph {
  SurfelGraph graph;
  SurfelGraphStats stats;
};

[[nodiscard]] SurfelGraph planar_surfel_graph(const SurfaceFans& fans, const std::vector<Vec3>& positions,
                                              const std::vector<Vec3>& normals, Interrupter* interrupter,
                                              SurfelGraphStats& stats);

} // namespace levelset::surfelgraph
