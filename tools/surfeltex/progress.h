#pragma once
/// @file progress.h
/// @brief Terminal progress bar for `surfeltex` subcommands: a `levelset::Interrupter`
/// that draws one bar per stage on stderr, records the wall time of every stage and
/// cancels on SIGINT (Ctrl-C).
///
/// The bar is drawn only when stderr is a terminal and `quiet` is false; otherwise the
/// object is silent but still times stages and still reports cancellation. All methods
/// are thread-safe (algorithms call `was_interrupted` from worker threads); output of
/// several bars (batch mode with `-j N`) is serialised through one global lock.
///
/// Typical use in a subcommand:
/// @code
///   surfeltex::cli::SigintGuard sigint;               // Ctrl-C -> cancel, not kill
///   surfeltex::cli::ProgressBar bar("bunny.sfl", quiet);
///   run_pipeline(..., &bar);                          // throws levelset::Cancelled on Ctrl-C
///   for (const auto& s : bar.stages()) ... s.name, s.seconds
/// @endcode

#include "levelset/base/interrupter.h"

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

namespace surfeltex::cli {

/// Wall time of one finished (or the running) stage.
struct StageTime {
  std::string name;
  double seconds = 0.0;
};

/// Installs a SIGINT handler for its lifetime: the first Ctrl-C sets the cancel flag
/// (every ProgressBar then reports `was_interrupted() == true`), a second one restores the
/// default handler so a third kills the process. The previous handler is restored on
/// destruction. Nesting is allowed (only the outermost guard installs the handler).
class SigintGuard {
public:
  SigintGuard();
  ~SigintGuard();
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;
};

/// True once SIGINT was received under a SigintGuard (or request_cancel() was called).
[[nodiscard]] bool cancel_requested();
/// Sets the global cancel flag (what the SIGINT handler does; also for tests).
void request_cancel();
/// Clears the global cancel flag.
void reset_cancel();

/// True if `stream` is attached to a terminal.
[[nodiscard]] bool is_terminal(std::FILE* stream);

class ProgressBar : public levelset::Interrupter {
public:
  /// @param label  prefix of every bar (e.g. the input file name); may be empty
  /// @param quiet  never draw (timings and cancellation still work)
  /// @param stream where to draw; drawing happens only if it is a terminal
  explicit ProgressBar(std::string label = {}, bool quiet = false, std::FILE* stream = stderr);
  ~ProgressBar() override;
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void start(const std::string& stage) override;
  void end() override;
  bool was_interrupted(double percent = -1.0) override;

  /// True if this bar draws (terminal and not quiet).
  [[nodiscard]] bool drawing() const { return drawing_; }
  /// Stages seen so far, in order, with their wall time (a running stage: time so far).
  [[nodiscard]] std::vector<StageTime> stages() const;
  /// Sum of the stage times of every stage called `name`.
  [[nodiscard]] double seconds(const std::string& name) const;

private:
  using Clock = std::chrono::steady_clock;
  void draw_locked(double percent, bool final_line);

  std::string label_;
  std::FILE* stream_;
  bool drawing_;
  mutable std::mutex mutex_;
  std::vector<StageTime> stages_;
  bool running_ = false;
  Clock::time_point stage_start_{};
  Clock::time_point last_draw_{};
  double last_percent_ = -2.0;
};

} // namespace surfeltex::cli
