#pragma once
// The one place work is spread over threads.
#include <cstdint>
#include <functional>

namespace warpslice {

/// Number of threads `requested` resolves to: 0 means all hardware threads.
int resolve_thread_count(int requested);

/// Calls body(begin, end) over disjoint chunks of [0, count), on up to `threads` threads
/// (0: all). Chunks are taken dynamically; body must only write state owned by its range.
void parallel_for(std::int64_t count, int threads, std::int64_t chunk,
                  const std::function<void(std::int64_t, std::int64_t)>& body);

}  // namespace warpslice
