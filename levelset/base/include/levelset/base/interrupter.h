#pragma once
/// @file interrupter.h
/// @brief Progress reporting and cancellation for long computations.
///
/// Long-running algorithms take an `Interrupter*` (may be null) and call
/// `was_interrupted(percent)` regularly; when it returns true they stop and throw
/// `levelset::Cancelled`. The CLI implements it as a progress bar, the Qt plugin as a
/// progress dialog with a Cancel button. Implementations must be thread-safe:
/// algorithms may call it from worker threads.

#include "levelset/base/error.h"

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

/// Marks a named stage on an interrupter (may be null) for its lifetime: start() on
/// construction, end() on destruction, also when an exception leaves the stage.
class StageScope {
public:
  StageScope(Interrupter* interrupter, const std::string& stage) : interrupter_(interrupter) {
    if (interrupter_ != nullptr) interrupter_->start(stage);
  }
  ~StageScope() {
    if (interrupter_ != nullptr) interrupter_->end();
  }
  StageScope(const StageScope&) = delete;
  StageScope& operator=(const StageScope&) = delete;

private:
  Interrupter* interrupter_;
};

/// Helper for algorithms: throws Cancelled if `interrupter` asks to stop.
inline void check_interrupt(Interrupter* interrupter, double percent = -1.0) {
  if (interrupter != nullptr && interrupter->was_interrupted(percent)) throw Cancelled();
}

} // namespace levelset
