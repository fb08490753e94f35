#pragma once
/// @file topology.h
/// @brief Digital topology for topology-preserving level-set evolution (Han, Xu & Prince,
/// "A topology preserving level set method for geometric deformable models", PAMI 2003).
///
/// The inside (phi < 0) is the foreground, with 26-connectivity; the outside (phi >= 0)
/// the background, with 6-connectivity. A node may change sign only if it is a simple
/// point: removing/adding it changes neither foreground nor background topology.
/// Bertrand's characterisation: x is simple iff T26(x, X) = 1 and T6(x, complement) = 1.

#include "levelset/numerics/level_set.h"

#include <cstdint>

#include <vector>

namespace levelset::numerics {

/// Neighbourhood as a 27-bit mask: bit neighbor_index(dx,dy,dz) set = foreground (the centre bit is ignored).
using Neighborhood27 = std::uint32_t;

/// Number of 26-connected foreground components in the 26-neighbourhood of the centre.
[[nodiscard]] int topological_number_foreground(Neighborhood27 n);
/// Number of 6-connected background components in the 18-neighbourhood that are 6-adjacent to the centre.
[[nodiscard]] int topological_number_background(Neighborhood27 n);
/// True iff the centre is a simple point for (26, 6) connectivity.
[[nodiscard]] bool is_simple_point(Neighborhood27 n);

/// Topology-preserving correction after an update old -> new (both laid out like
/// grid.values()): every node whose sign changed is accepted only if it is simple in the
/// current sign configuration, visited in a fixed order (block slot, then node), so the
/// result does not depend on the thread count; a refused node is set to
/// epsilon * sign(old) and, if `refused` is given, its grid coordinates are appended there.
/// Returns the number of refused nodes. `blocks`: the slots that may hold a sign change, in
/// increasing order (null: every block); the others are not scanned.
template <typename Real>
std::int64_t preserve_topology(const SparseGrid<Real>& grid, const Real* old_values, Real* new_values, Real epsilon,
                               std::vector<Index3>* refused = nullptr,
                               const std::vector<std::int64_t>* blocks = nullptr);

/// Number of connected components of the inside (26-connected) or of the outside
/// (6-connected, including the unallocated far field) of a level set.
template <typename Real>
[[nodiscard]] int count_components(const LevelSetT<Real>& phi, bool inside);

extern template std::int64_t preserve_topology<float>(const SparseGrid<float>&, const float*, float*, float,
                                                      std::vector<Index3>*, const std::vector<std::int64_t>*);
extern template std::int64_t preserve_topology<double>(const SparseGrid<double>&, const double*, double*, double,
                                                       std::vector<Index3>*, const std::vector<std::int64_t>*);
extern template int count_components<float>(const LevelSetT<float>&, bool);
extern template int count_components<double>(const LevelSetT<double>&, bool);

} // namespace levelset::numerics
