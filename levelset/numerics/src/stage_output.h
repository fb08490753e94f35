#pragma once
/// @file stage_output.h
/// @brief What every update kernel does with a block it has written: nodes beyond the
/// domain (in partly covered boundary blocks) read as far field, and the last Runge–Kutta
/// stage records the block's band statistics and whether a node changed its sign against
/// phi^n, so that the band upkeep and the topology constraint need no pass of their own.
/// Internal to the evolution.

#include "levelset/numerics/evolution.h"

namespace levelset::numerics::detail {

/// @param phi_n block b's values at phi^n; @param o block b's output (512 values);
/// @param band null in intermediate stages (then nothing is recorded).
template <typename Real>
void finish_stage_block(const SparseGrid<Real>& grid, std::int64_t b, const Real* phi_n, Real* o,
                        SubstepReport* report, BlockBandStats* band) {
  const Index3 origin = grid.block_origin(b), dims = grid.geometry().dims;
  const Real bg = grid.background();
  if (origin.x + kBlockSize > dims.x || origin.y + kBlockSize > dims.y || origin.z + kBlockSize > dims.z) {
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x)
          if (origin.x + x >= dims.x || origin.y + y >= dims.y || origin.z + z >= dims.z) o[local_index(x, y, z)] = bg;
  }
  if (band == nullptr) return;
  band[b] = block_band_stats(grid, b, o);
  int changed = 0;
  for (int i = 0; i < kBlockVoxels; ++i) changed += (phi_n[i] < Real(0)) != (o[i] < Real(0)) ? 1 : 0;
  if (report != nullptr) report[b].sign_changed = changed > 0;
}

} // namespace levelset::numerics::detail
