#pragma once
/// @file step_observer.h
/// @brief Hook through which the evolution drives things that move with the interface
/// (the surfel tracker), stage by stage, so they integrate with the same TVD-RK scheme as phi.

#include "levelset/numerics/field_sampler.h"

namespace levelset::numerics {

class StepObserver {
public:
  virtual ~StepObserver() = default;
  /// Called once per Runge–Kutta stage of a time step, before phi is advanced.
  /// `field` samples the stage's input time level; the observer should take the same
  /// Euler substep (x_stage = x_in + dt * field.velocity(x_in)) and combine it as the
  /// scheme says: TVD-RK2 (Heun) x = (x0 + x2)/2; TVD-RK3 x1 = x0 + dt v(x0),
  /// x2 = 3/4 x0 + 1/4 (x1 + dt v(x1)), x = 1/3 x0 + 2/3 (x2 + dt v(x2)).
  /// @param stage 0-based stage index, @param stages total stages of the scheme (1, 2 or 3).
  virtual void on_stage(const FieldSampler& field, double dt, int stage, int stages) = 0;
  /// Called after the step (and any reinitialisation) is complete: `field` is the new
  /// time level; the tracker projects its points back onto phi = 0 here.
  virtual void on_step_end(const FieldSampler& field, double time, int step) = 0;
};

} // namespace levelset::numerics
