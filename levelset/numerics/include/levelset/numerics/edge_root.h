#pragma once
/// @file edge_root.h
/// @brief The zero of phi along a grid edge, from the four values phi(-1), phi(0), phi(1),
/// phi(2) at consecutive nodes (the edge runs from node 0 to node 1): the kernel of every
/// zero-crossing measure.
#include <algorithm>

namespace levelset::numerics {

/// Root in [0, 1] of the cubic through the four values (Newton from the linear root).
/// Falls back to the linear root when `cubic` is false. Requires f0 and f1 of opposite sign.
inline double edge_root(double fm, double f0, double f1, double f2, bool cubic) {
  double x = f0 / (f0 - f1);
  if (!cubic) return x;
  for (int it = 0; it < 4; ++it) {
    // Lagrange basis on nodes -1, 0, 1, 2 and its derivative
    const double l0 = -x * (x - 1) * (x - 2) / 6, l1 = (x + 1) * (x - 1) * (x - 2) / 2,
                 l2 = -(x + 1) * x * (x - 2) / 2, l3 = (x + 1) * x * (x - 1) / 6;
    const double d0 = -(3 * x * x - 6 * x + 2) / 6, d1 = (3 * x * x - 4 * x - 1) / 2,
                 d2 = -(3 * x * x - 2 * x - 2) / 2, d3 = (3 * x * x - 1) / 6;
    const double f = fm * l0 + f0 * l1 + f1 * l2 + f2 * l3, df = fm * d0 + f0 * d1 + f1 * d2 + f2 * d3;
    if (df == 0.0) break;
    x = std::clamp(x - f / df, 0.0, 1.0);
  }
  return x;
}

} // namespace levelset::numerics
