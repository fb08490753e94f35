#include "levelset/base/parallel.h"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace levelset {

int thread_count() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

void set_thread_count(int n) {
#if defined(_OPENMP)
  if (n <= 0) n = omp_get_num_procs();
  omp_set_num_threads(n);
#else
  (void)n;
#endif
}

} // namespace levelset
