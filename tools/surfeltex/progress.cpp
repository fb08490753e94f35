// Terminal progress bar and SIGINT cancellation (see progress.h).
#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cmath>

namespace surfeltex::cli {
namespace {

volatile std::sig_atomic_t g_sigint_count = 0;
std::atomic<bool> g_cancel{false};
std::mutex g_guard_mutex;
int g_guard_depth = 0;
void (*g_previous_handler)(int) = SIG_DFL;

/// One lock for all terminal output, so bars of parallel batch jobs never interleave mid-line.
std::mutex& output_mutex() {
  static std::mutex m;
  return m;
}

extern "C" void on_sigint(int) {
  g_sigint_count = g_sigint_count + 1;
  g_cancel.store(true);
  if (g_sigint_count >= 2) std::signal(SIGINT, SIG_DFL);
}

constexpr int kBarWidth = 30;
constexpr auto kRedrawInterval = std::chrono::milliseconds(100);

} // namespace

SigintGuard::SigintGuard() {
  std::lock_guard lock(g_guard_mutex);
  if (g_guard_depth++ == 0) {
    g_sigint_count = 0;
    g_previous_handler = std::signal(SIGINT, on_sigint);
    if (g_previous_handler == SIG_ERR) g_previous_handler = SIG_DFL;
  }
}

SigintGuard::~SigintGuard() {
  std::lock_guard lock(g_guard_mutex);
  if (--g_guard_depth == 0) std::signal(SIGINT, g_previous_handler);
}

bool cancel_requested() { return g_cancel.load(); }
void request_cancel() { g_cancel.store(true); }
void reset_cancel() { g_cancel.store(false); }

bool is_terminal(std::FILE* stream) { return stream != nullptr && ::isatty(::fileno(stream)) == 1; }

ProgressBar::ProgressBar(std::string label, bool quiet, std::FILE* stream)
    : label_(std::move(label)), stream_(stream), drawing_(!quiet && is_terminal(stream)) {}

ProgressBar::~ProgressBar() {
  std::lock_guard lock(mutex_);
  if (running_ && drawing_) draw_locked(-1.0, true);
}

void ProgressBar::start(const std::string& stage) {
  std::lock_guard lock(mutex_);
  if (running_) { // an unfinished stage: close it first
    stages_.back().seconds = std::chrono::duration<double>(Clock::now() - stage_start_).count();
    if (drawing_) draw_locked(-1.0, true);
  }
  stages_.push_back({stage, 0.0});
  running_ = true;
  stage_start_ = Clock::now();
  last_percent_ = -2.0;
  if (drawing_) draw_locked(0.0, false);
}

void ProgressBar::end() {
  std::lock_guard lock(mutex_);
  if (!running_) return;
  stages_.back().seconds = std::chrono::duration<double>(Clock::now() - stage_start_).count();
  if (drawing_) draw_locked(100.0, true);
  running_ = false;
}

bool ProgressBar::was_interrupted(double percent) {
  if (drawing_) {
    std::unique_lock lock(mutex_, std::try_to_lock); // never stall a worker thread on drawing
    if (lock.owns_lock() && running_) {
      const auto now = Clock::now();
      const bool moved = std::floor(percent) != std::floor(last_percent_);
      if (moved && now - last_draw_ >= kRedrawInterval) draw_locked(percent, false);
    }
  }
  return cancel_requested();
}

std::vector<StageTime> ProgressBar::stages() const {
  std::lock_guard lock(mutex_);
  std::vector<StageTime> out = stages_;
  if (running_ && !out.empty())
    out.back().seconds = std::chrono::duration<double>(Clock::now() - stage_start_).count();
  return out;
}

double ProgressBar::seconds(const std::string& name) const {
  double total = 0.0;
  for (const StageTime& s : stages())
    if (s.name == name) total += s.seconds;
  return total;
}

void ProgressBar::draw_locked(double percent, bool final_line) {
  last_draw_ = Clock::now();
  last_percent_ = percent;
  const double elapsed = std::chrono::duration<double>(last_draw_ - stage_start_).count();
  const std::string& stage = stages_.empty() ? std::string() : stages_.back().name;
  std::string bar;
  if (percent >= 0.0) {
    const double p = std::clamp(percent, 0.0, 100.0);
    const int filled = int(std::lround(p / 100.0 * kBarWidth));
    bar = "[" + std::string(std::size_t(filled), '#') + std::string(std::size_t(kBarWidth - filled), '.') + "]";
    char pct[16];
    std::snprintf(pct, sizeof pct, " %3d%%", int(p));
    bar += pct;
  } else {
    bar = "[" + std::string(kBarWidth, '~') + "]     ";
  }
  std::lock_guard out(output_mutex());
  std::fprintf(stream_, "\r\033[2K%s%s%-22s %s %6.1fs%s", label_.c_str(), label_.empty() ? "" : ": ",
               stage.c_str(), bar.c_str(), elapsed, final_line ? "\n" : "");
  std::fflush(stream_);
}

} // namespace surfeltex::cli
