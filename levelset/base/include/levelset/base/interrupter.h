#pragma once
/// @file interrupter.h
/// @brief Progress reporting and cancellation for long computations.
///
/// Long-running algorithms take an `Interrupter*` (may be null) and call
/// `was_interrupted(percent)` regularly; when it returns true they stop and throw
/// `levelset::Cancelled`. The CLI implements it as a progress bar, the Qt plugin as a
/// progress dialog with a Cancel button. Implementations must be thread-safe:
/// algorithms may call it from worker threads.

#include <stdexcept>
#include <string>

namespace levelset {

class Interrupter {
public:
  virtual ~Interrupter() = default;
  /// A named stage begins (e.g. "signed distance", "curvature flow").
  virtual void start(const std::string& /*stage*/) {}
  /// The current stage has finished.
  virtual void end() {}
  /// @param percent progress of the current stage in [0, 100], or negative if unknown.
  /// @return true if the user asked to cancel.
  virtual bool was_interrupted(double /*percent*/ = -1.0) { return false; }
};

/// Thrown by an algorithm that was cancelled through its Interrupter.
class Cancelled : public std::runtime_error {
public:
  Cancelled() : std::runtime_error("cancelled") {}
};

/// Helper for algorithms: throws Cancelled if `interrupter` asks to stop.
inline void check_interrupt(Interrupter* interrupter, double percent = -1.0) {
  if (interrupter != nullptr && interrupter->was_interrupted(percent)) throw Cancelled();
}

} // namespace levelset
