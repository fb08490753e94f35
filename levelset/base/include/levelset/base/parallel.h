#pragma once
/// @file parallel.h
/// @brief The project's one parallel-for. Algorithms call this, never OpenMP directly.
///
/// `parallel_for(begin, end, grain, fn)` calls fn(i) for every i in [begin, end).
/// grain == 0 runs serially (debugging, determinism checks). Work is split in
/// static chunks, so results never depend on scheduling as long as fn(i) writes only
/// to slots owned by i.

#include "levelset/base/interrupter.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace levelset {

/// Number of worker threads used by parallel_for (OpenMP's setting, or 1 without OpenMP).
int thread_count();
/// Sets the number of worker threads (n <= 0: the machine's default).
void set_thread_count(int n);

template <typename Fn>
void parallel_for(std::int64_t begin, std::int64_t end, std::int64_t grain, Fn&& fn) {
  if (grain <= 0 || end - begin <= grain) {
    for (std::int64_t i = begin; i < end; ++i) fn(i);
    return;
  }
#if defined(_OPENMP)
#pragma omp parallel for schedule(static)
  for (std::int64_t i = begin; i < end; ++i) fn(i);
#else
  for (std::int64_t i = begin; i < end; ++i) fn(i);
#endif
}

/// fn(i) for every i in [0, n) through parallel_for, in blocks with a progress and
/// cancellation check (percent done) before each. @throw Cancelled
template <typename Fn>
void parallel_for_blocks(std::size_t n, Interrupter* interrupter, Fn&& fn) {
  const std::int64_t block = 16384;
  for (std::int64_t begin = 0; begin < std::int64_t(n); begin += block) {
    check_interrupt(interrupter, 100.0 * double(begin) / double(n));
    const std::int64_t end = std::min<std::int64_t>(std::int64_t(n), begin + block);
    parallel_for(begin, end, 256, [&](std::int64_t i) { fn(std::size_t(i)); });
  }
}

} // namespace levelset
