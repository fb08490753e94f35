#pragma once
// Private to the surfel graph (surfel_graph.cpp, edge_flips.cpp): the rings of a rotation
// system, each surfel's neighbours in counter-clockwise order seen from outside.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace levelset::surfelgraph::detail {

using Rings = std::vector<std::vector<std::uint32_t>>;

/// Position of `who` in ring `of`, or the ring's size if absent.
inline std::size_t slot(const Rings& rings, std::uint32_t of, std::uint32_t who) {
  const auto& r = rings[of];
  return std::size_t(std::find(r.begin(), r.end(), who) - r.begin());
}

inline bool adjacent(const Rings& rings, std::uint32_t a, std::uint32_t b) { return slot(rings, a, b) < rings[a].size(); }

/// Removes `who` from the ring of `of`; false if it was not there.
inline bool drop_member(Rings& rings, std::uint32_t of, std::uint32_t who) {
  auto& r = rings[of];
  const auto it = std::find(r.begin(), r.end(), who);
  if (it == r.end()) return false;
  r.erase(it);
  return true;
}

} // namespace levelset::surfelgraph::detail
