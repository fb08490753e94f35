#pragma once
/// @file parallel.h
/// @brief The project's one parallel-for. Algorithms call this, never OpenMP directly.
///
/// `parallel_for(begin, end, grain, fn)` calls fn(i) for every i in [begin, end).
/// grain == 0 runs serially (debugging, determinism checks). Work is split in
/// static chunks, so results never depend on scheduling as long as fn(i) writes only
/// to slots owned by i.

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

} // namespace levelset
