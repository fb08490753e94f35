#pragma once
// Private to the surfel graph (surfel_graph.cpp): edge flips of its triangulation, which keep
// the rotation system a sphere's. Steps 7 and 8 of planar_surfel_graph (surfel_graph.h).
#include "levelset/base/vec.h"
#include "levelset/base/interrupter.h"
#include "rotation_system.h"

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace levelset::surfelgraph::detail {

/// Edge lengths of the triangulation: the 3D chord, or for an edge made by an intrinsic flip
/// its length across the unfolded pair of triangles it replaced (Bobenko & Springborn 2007).
class EdgeLengths {
public:
  explicit EdgeLengths(const std::vector<Vec3>& positions) : positions_(positions) {}
  [[nodiscard]] double operator()(std::uint32_t a, std::uint32_t b) const;
  void set(std::uint32_t a, std::uint32_t b, double length);
  void erase(std::uint32_t a, std::uint32_t b);

private:
  const std::vector<Vec3>& positions_;
  std::unordered_map<std::uint64_t, double> intrinsic_;
};

/// Cotangent of the angle facing the side `opposite` in the triangle of side lengths
/// (opposite, b, c).
[[nodiscard]] double cotangent_facing(double opposite, double b, double c);

/// Step 7: flips each edge to the other diagonal of its two triangles where that pair fits the
/// surfel normals better (a data-dependent triangulation, Dyn, Levin & Rippa 1990); returns
/// the flips. See planar_surfel_graph.
std::size_t fit_edges_to_normals(Rings& rings, const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                 Interrupter* interrupter);

/// Step 8: intrinsic flips to the Delaunay triangulation of the polyhedral surface the
/// triangles make (Bobenko & Springborn 2007), lengths updated; returns the flips.
std::size_t intrinsic_delaunay_flips(Rings& rings, EdgeLengths& lengths, Interrupter* interrupter);

} // namespace levelset::surfelgraph::detail
