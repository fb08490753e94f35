#pragma once
/// @file splatlod.h
/// @brief Level of detail for splat rendering, computed once per model: an order of the
/// surfels whose prefixes are spatially even subsets (nested grid sampling: level l keeps
/// one surfel per occupied cell of a grid of spacing s_l, each level about twice as many
/// surfels as the one before), and a frame-time budget that picks the level to draw while
/// the view moves.

#include "surfelscene.h"

#include <cstdint>
#include <vector>

namespace surfeltex {

struct SplatLevels {
  /// Surfel indices, coarsest level first; every surfel exactly once.
  std::vector<std::uint32_t> order;
  /// Prefix length of each level, ascending; the last one is the surfel count.
  std::vector<int> ends;
  /// Per level: the grid spacing of its sampling (0 for the last level, the whole model).
  /// Drawing the prefix of level l with radii of at least `cell[l]` leaves no holes on an
  /// evenly sampled surface.
  std::vector<float> cell;
};

/// Builds the levels; the coarsest has about `coarsest` surfels (fewer surfels than twice
/// that: a single level). Deterministic (fixed random seed).
SplatLevels buildSplatLevels(const SurfelData& data, int coarsest = 8192);

/// Chooses how many splats to draw while the view moves so a frame takes about `budget`
/// seconds: learns the cost per splat from the frames it is told about.
class FrameBudget {
public:
  explicit FrameBudget(double budgetSeconds = 1.0 / 15.0) : m_budget(budgetSeconds) {}
  /// The index of the level to draw (the finest whose estimated time fits the budget; the
  /// coarsest if none does).
  int chooseLevel(const SplatLevels& levels) const;
  /// A frame of `splats` splats took `seconds`.
  void record(int splats, double seconds);
  /// Time a frame costs besides the splats (e.g. the window system showing it); the splats
  /// get the rest of the budget, at least a quarter of it.
  void recordOverhead(double seconds);
  double secondsPerSplat() const { return m_secondsPerSplat; }
  double overhead() const { return m_overhead; }
  double budget() const { return m_budget; }

private:
  double m_budget;
  double m_secondsPerSplat = 0.0; ///< 0: nothing measured yet
  double m_overhead = 0.0;
};

} // namespace surfeltex
