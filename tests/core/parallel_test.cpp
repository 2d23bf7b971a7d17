#include "warpslice/core/parallel.hpp"

#include <atomic>
#include <vector>

#include <gtest/gtest.h>

namespace warpslice {
namespace {

// Scratch kept per worker_index() must never be shared by two running bodies of one loop: each
// index lies in [0, threads), and a loop that runs serially inside a body sees 0, then its
// caller's index again.
TEST(ParallelFor, WorkerIndexNamesOneOfTheTeamsThreads) {
  for (const int requested : {0, 1, 2, 3}) {
    const int threads = resolve_thread_count(requested);  // 0: all hardware threads
    std::vector<std::atomic<int>> running(static_cast<std::size_t>(threads));
    std::atomic<int> out_of_range{0}, shared{0}, nested_not_zero{0}, not_restored{0};
    parallel_for(96, requested, 1, [&](std::int64_t, std::int64_t) {
      const int worker = worker_index();
      if (worker < 0 || worker >= threads) {
        ++out_of_range;
        return;
      }
      if (running[static_cast<std::size_t>(worker)].fetch_add(1) != 0) ++shared;
      parallel_for(1, threads, 1, [&](std::int64_t, std::int64_t) {
        if (worker_index() != 0) ++nested_not_zero;
      });
      if (worker_index() != worker) ++not_restored;
      volatile double spin = 0;  // long enough that the threads' bodies overlap
      for (int k = 0; k < 20000; ++k) spin = spin + 1.0;
      running[static_cast<std::size_t>(worker)].fetch_sub(1);
    });
    EXPECT_EQ(out_of_range.load(), 0) << threads << " threads";
    EXPECT_EQ(shared.load(), 0) << threads << " threads";
    EXPECT_EQ(nested_not_zero.load(), 0) << threads << " threads";
    EXPECT_EQ(not_restored.load(), 0) << threads << " threads";
  }
  EXPECT_EQ(worker_index(), 0) << "outside any loop";
}

}  // namespace
}  // namespace warpslice
