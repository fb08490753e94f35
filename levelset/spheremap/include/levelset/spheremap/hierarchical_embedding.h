#pragma once
/// @file hierarchical_embedding.h
/// @brief A spherical map of the surfels that gives each part of the surface a share of the
/// sphere: a coarse-to-fine embedding of their neighbour graph (after Praun & Hoppe 2003,
/// "Spherical parametrization and remeshing") that lowers an angle-and-area distortion.
///
/// The Tutte embedding (tutte_embedding.h) is near conformal, and a conformal map crowds a
/// long thin part into a sliver whose size falls exponentially with its length: a long leg
/// can get less than the stored float angles' precision, so as stored its surfels share a
/// direction and a texture gives the leg one colour. Smoothing such a map cannot
/// spread it again, as its directions are already equal to rounding. So this map is built so
/// that it never crowds:
/// 1. The same planar graph as the Tutte embedding's (levelset/surfelgraph/surfel_graph.h) is simplified by
///    half-edge collapses, shortest 3D edge first, down to a tetrahedron (progressive_mesh.h).
/// 2. The tetrahedron goes on a regular one on the sphere.
/// 3. The collapses are undone in reverse order. Each surfel put back goes to the centroid of
///    its ring's kernel (the points from which every triangle about it is counter-clockwise;
///    the surfel it was collapsed into is on the kernel's boundary, so the kernel is never
///    empty), then moves within the kernel to lower the distortion of its triangles. Every
///    quarter more surfels, all of them are relaxed the same way; at the end, 20 times.
/// Each step keeps every triangle counter-clockwise, so the map embeds the graph at every
/// level. The distortion of a triangle is Degener et al. (2003)'s: (s1/s2 + s2/s1) (s1 s2 +
/// 1/(s1 s2))^theta, s1, s2 the singular values of its map to the sphere (areas scaled to
/// the sphere's), weighted by its area. The first factor is the angle distortion (MIPS), the
/// second the area distortion; both grow without bound as the triangle flattens or shrinks.
/// theta trades angle distortion (and with it flipped mesh triangles) against the share of
/// the sphere thin parts get: a smaller theta flips fewer and crowds more. Even small theta
/// does not crowd like the conformal map, as the coarse levels fix how much of the sphere
/// each part gets before the fine ones relax; 0.1 leaves a texture some room on thin parts.
///
/// The price is angle distortion wherever the conformal map would have crowded, and with it
/// flipped mesh triangles where the mesh's triangles are not the graph's (slivers). So this is
/// a fallback for maps that crowd.

#include "levelset/base/vec.h"
#include "levelset/base/interrupter.h"
#include "levelset/surfelgraph/fans.h"
#include "levelset/surfelgraph/surfel_graph.h"

#include <cstddef>
#include <vector>

namespace levelset::spheremap {

struct HierarchicalStats {
  std::size_t graph_edges = 0;        ///< edges of the planar graph
  std::size_t collapses = 0;          ///< half-edge collapses down to the tetrahedron
  std::size_t relaxed_collapses = 0;  ///< of them, made without the 3D checks (none was left with them)
  std::size_t sweeps = 0;             ///< relaxations of all surfels of a level
  std::size_t moves = 0;              ///< descent steps taken by single surfels
  double energy = 0.0;                ///< final distortion per unit area (2^1.1 for an isometry up to scale)
  double seconds_graph = 0.0;
  double seconds_simplify = 0.0;
  double seconds_refine = 0.0;
};

/// Unit sphere directions of the surfels. @param center the sphere's centre (for the final
/// rotation only, as for the Tutte embedding). @param fans build_surface_fans of these surfels.
/// @param graph planar_surfel_graph of the same, if built already (else built here)
/// @throw Error (Usage) on mismatched sizes or fewer than 4 surfels,
/// (Internal) if the graph is not a triangulated sphere, levelset::Cancelled
[[nodiscard]] std::vector<Vec3> hierarchical_directions(const surfelgraph::SurfaceFans& fans, const std::vector<Vec3>& positions,
                                                        const std::vector<Vec3>& normals, const Vec3& center,
                                                        Interrupter* interrupter = nullptr,
                                                        HierarchicalStats* stats = nullptr,
                                                        const surfelgraph::PlanarSurfelGraph* graph = nullptr);

/// The same, with the fans built with FanOptions' defaults.
[[nodiscard]] std::vector<Vec3> hierarchical_directions(const std::vector<Vec3>& positions,
                                                        const std::vector<Vec3>& normals, const Vec3& center,
                                                        Interrupter* interrupter = nullptr,
                                                        HierarchicalStats* stats = nullptr);

} // namespace levelset::spheremap
