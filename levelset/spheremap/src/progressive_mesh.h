#pragma once
// Private to the mapping code (hierarchical_embedding.cpp): a triangulated sphere as rings,
// simplified by half-edge collapses down to a tetrahedron and refined back by undoing them
// (Hoppe's progressive mesh, with the surviving vertices' positions kept).
#include "levelset/base/vec.h"
#include "levelset/surfelgraph/surfel_graph.h"
#include "levelset/base/interrupter.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace levelset::spheremap::detail {


using Ring = std::vector<std::uint32_t>;

/// Every ring counter-clockwise seen from outside: consecutive members make a triangle with
/// the centre. @throw Error (Internal) unless the graph is a triangulated sphere (every
/// face a triangle, V - E + F = 2, no vertex with fewer than 3 neighbours).
[[nodiscard]] std::vector<Ring> triangulated_sphere(const surfelgraph::SurfelGraph& graph);

/// One half-edge collapse: `removed` went into `kept`; `ring` is the removed vertex's ring at
/// that moment, starting at `kept`.
struct Collapse {
  std::uint32_t removed, kept;
  Ring ring;
};

struct SimplificationStats {
  std::size_t collapses = 0;
  std::size_t relaxed = 0; ///< of them made without the 3D orientation check (none was left with it)
};

/// Collapses shortest 3D edge first, down to a tetrahedron; `rings` become the tetrahedron's
/// (the removed vertices' rings empty). A collapse keeps the rings a triangulated sphere (the
/// link condition, no vertex below 3 neighbours) and, while any collapse can, no 3D triangle
/// turned over and no kept vertex above 24 neighbours. Returns the collapses in the order made.
/// @throw std::runtime_error if it stops above 4 vertices (not a sphere), levelset::Cancelled
[[nodiscard]] std::vector<Collapse> simplify_to_tetrahedron(std::vector<Ring>& rings,
                                                            const std::vector<Vec3>& positions,
                                                            Interrupter* interrupter, SimplificationStats& stats);

/// Undoes one collapse (the last one not undone yet): the rings as they were before it.
void undo_collapse(std::vector<Ring>& rings, const Collapse& collapse);

} // namespace levelset::spheremap::detail
