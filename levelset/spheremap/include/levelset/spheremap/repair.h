#pragma once
/// @file repair.h
/// @brief Fold-over repair of a spherical parameterization, from the surfels alone (no mesh).
///
/// A surfel is folded when one of its consensus triangles is not positively oriented on the
/// sphere (quality.h, fold_mask()). The repair works in two stages, each bounded by counts of
/// rounds and sweeps, never by time:
/// 1. *Local rounds*: the folded surfels and a dilated neighbourhood are moved, Gauss–Seidel,
///    to the normalised weighted centroid of their fan ring on the sphere, the surfels around
///    the region staying fixed: a spherical Tutte embedding of the region with a fixed
///    boundary (Tutte 1963; Gotsman, Gu, Sheffer 2003 "Fundamentals of spherical
///    parameterization for 3D meshes"; Saba, Yavneh, Gotsman, Sheffer 2005 "Practical
///    spherical embedding of manifold triangle meshes"). Regions still folded after a round
///    grow by more rings, and the state with the fewest folded surfels is kept (the input if
///    no round improved it).
/// 2. *Global stage*, when folds remain (whole limbs folded onto the body): every surfel is
///    relaxed, and the collapse of the iteration to a point is prevented by re-centring the
///    directions after each sweep (Gu, Wang, Chan, Thompson, Yau 2004), over-relaxed. It
///    trades area distortion for fewer folds and is kept only where it lowers the fold count.

#include "levelset/base/interrupter.h"
#include "levelset/base/vec.h"
#include "levelset/surfelgraph/fans.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace levelset::spheremap {

struct RepairOptions {
  int dilation = 3;              ///< rings around the folded surfels relaxed with them (first round)
  int growth = 2;                ///< further rings per round while folds remain
  int max_rounds = 40;           ///< detect + relax rounds
  int sweeps_per_round = 200;    ///< Gauss–Seidel sweeps per round (fewer once converged)
  double tolerance = 1e-10;      ///< a sweep whose largest move (radians) is below this ends the round
  int patience = 4;              ///< stop after this many rounds without fewer folded surfels
  /// Sweeps of the global stage (all surfels, re-centred) run when the local rounds leave
  /// folds; 0 = no global stage.
  int global_sweeps = 20000;
  int global_check_every = 25;   ///< global sweeps between two fold counts
  /// Successive over-relaxation factor of the global sweeps (1.9 and above diverge).
  double global_over_relaxation = 1.5;
  int global_patience = 80;      ///< stop the global stage after this many counts without gain
  /// Budget of the whole repair: surfel updates (one surfel moved to its ring's centroid),
  /// summed over both stages. The repair stops where it is once the budget is spent, so
  /// its result is the same on any machine under any load.
  std::int64_t max_updates = 2'000'000'000;
};

struct RepairStats {
  std::size_t folded_before = 0; ///< folded surfels found first
  std::size_t folded_after = 0;  ///< folded surfels left (0 = success)
  std::size_t moved = 0;         ///< surfels whose direction the repair changed
  int rounds = 0;
  std::int64_t sweeps = 0;
  std::int64_t global_sweeps = 0; ///< of them, sweeps of the global stage
  std::int64_t updates = 0;       ///< surfel updates (against RepairOptions::max_updates)
  bool budget_spent = false;      ///< the repair stopped at max_updates
  double seconds = 0.0;           ///< wall time (reported, never decides anything)
};

/// Repairs fold-overs in place. Surfels that are not folded and not near a fold keep their
/// direction bit for bit. @param fans build_surface_fans() of the surface being parameterized.
/// @throw Error (BadInput) on mismatched sizes, Cancelled
RepairStats repair_foldovers(const surfelgraph::SurfaceFans& fans, std::vector<Vec3>& directions,
                             const RepairOptions& options = {}, Interrupter* interrupter = nullptr);

} // namespace levelset::spheremap
