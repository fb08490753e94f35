#pragma once
/// @file python_interrupter.h
/// @brief Progress and cancellation of a library call that runs without the GIL: an optional
/// Python callback progress(stage, percent) and Ctrl-C (KeyboardInterrupt), both checked
/// with the GIL re-acquired, from the calling thread only, at most every 50 ms.

#include "levelset/base/interrupter.h"

#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace surfeltex::python {

class PythonInterrupter final : public levelset::Interrupter {
public:
  /// @param progress a callable (stage: str, percent: float) or None
  explicit PythonInterrupter(pybind11::object progress) : progress_(std::move(progress)) {}

  void start(const std::string& stage) override {
    const std::lock_guard lock(mutex_);
    stage_ = stage;
  }
  bool was_interrupted(double percent) override {
    if (stop_.load()) return true;
    if (std::this_thread::get_id() != owner_) return false; // worker threads never take the GIL
    const auto now = std::chrono::steady_clock::now();
    if (now - last_check_ < std::chrono::milliseconds(50)) return false;
    last_check_ = now;
    const pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      error_.emplace(); // the KeyboardInterrupt, raised again once the call has unwound
      stop_ = true;
      return true;
    }
    if (!progress_.is_none()) {
      std::string stage;
      {
        const std::lock_guard lock(mutex_);
        stage = stage_;
      }
      try {
        progress_(stage, percent);
      } catch (pybind11::error_already_set& e) {
        error_.emplace(std::move(e));
        stop_ = true;
        return true;
      }
    }
    return false;
  }

  /// Raises the KeyboardInterrupt or the callback's exception that stopped the call, if any
  /// (with the GIL held).
  void raise_if_stopped() {
    if (error_) {
      pybind11::error_already_set e = std::move(*error_);
      error_.reset();
      throw e;
    }
  }

private:
  pybind11::object progress_;
  std::thread::id owner_ = std::this_thread::get_id();
  std::chrono::steady_clock::time_point last_check_{};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::string stage_;
  std::optional<pybind11::error_already_set> error_;
};

/// Runs fn(interrupter) without the GIL; a stop by Ctrl-C or the callback raises its Python
/// exception, any other error propagates to the module's translator.
template <typename Fn>
auto call_without_gil(pybind11::object progress, Fn&& fn) {
  PythonInterrupter interrupter(std::move(progress));
  try {
    const pybind11::gil_scoped_release release;
    return fn(&interrupter);
  } catch (const levelset::Cancelled&) {
    interrupter.raise_if_stopped();
    throw;
  }
}

} // namespace surfeltex::python
