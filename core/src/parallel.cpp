#include "warpslice/core/parallel.hpp"

#include <algorithm>

#include <omp.h>

namespace warpslice {

int resolve_thread_count(int requested) { return requested > 0 ? requested : std::max(1, omp_get_max_threads()); }

namespace {
// The index of the running body's thread in its parallel_for, kept by parallel_for itself (not
// read from OpenMP) so that it is 0 in a loop run serially inside another thread's body.
thread_local int t_worker = 0;
}  // namespace

int worker_index() { return t_worker; }

void parallel_for(std::int64_t count, int threads, std::int64_t chunk, ChunkBody body) {
  if (count <= 0) return;
  chunk = std::max<std::int64_t>(1, chunk);
  const std::int64_t chunks = (count + chunk - 1) / chunk;
  const int team = static_cast<int>(std::min<std::int64_t>(resolve_thread_count(threads), chunks));
  // The caller's index comes back however the loop ends (a serial body may throw).
  struct RestoreWorker {
    int index;
    ~RestoreWorker() { t_worker = index; }
  } restore{t_worker};
  if (team <= 1) {
    t_worker = 0;
    for (std::int64_t c = 0; c < chunks; ++c) body(c * chunk, std::min(count, (c + 1) * chunk));
    return;
  }
#pragma omp parallel num_threads(team)
  {
    t_worker = omp_get_thread_num();
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t c = 0; c < chunks; ++c) body(c * chunk, std::min(count, (c + 1) * chunk));
  }
}

}  // namespace warpslice
