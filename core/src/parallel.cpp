#include "warpslice/core/parallel.hpp"

#include <algorithm>

#include <omp.h>

namespace warpslice {

int resolve_thread_count(int requested) {
  return requested > 0 ? requested : std::max(1, omp_get_max_threads());
}

void parallel_for(std::int64_t count, int threads, std::int64_t chunk, ChunkBody body) {
  if (count <= 0) return;
  chunk = std::max<std::int64_t>(1, chunk);
  const std::int64_t chunks = (count + chunk - 1) / chunk;
  const int team = static_cast<int>(std::min<std::int64_t>(resolve_thread_count(threads), chunks));
  if (team <= 1) {
    for (std::int64_t c = 0; c < chunks; ++c) body(c * chunk, std::min(count, (c + 1) * chunk));
    return;
  }
#pragma omp parallel for num_threads(team) schedule(dynamic, 1)
  for (std::int64_t c = 0; c < chunks; ++c) body(c * chunk, std::min(count, (c + 1) * chunk));
}

}  // namespace warpslice
