// A deliberate data race through parallel_for: two chunks on two threads increment one plain
// counter. The ThreadSanitizer build must report it, and Archer must have announced itself (the
// test's expected output asks for both), or the silence over the real suites would prove
// nothing: a build that lost -fsanitize=thread passes everything, and one without Archer
// drowns in the OpenMP runtime's own unseen synchronization.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "warpslice/core/parallel.hpp"

int main() {
  long counter = 0;
  // Each chunk waits (relaxed, so TSan sees no ordering) until the other chunk's thread has
  // started: both threads then really take part, whatever the scheduler does.
  std::atomic<int> started{0};
  warpslice::parallel_for(2, 2, 1, [&](std::int64_t, std::int64_t) {
    started.fetch_add(1, std::memory_order_relaxed);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (started.load(std::memory_order_relaxed) < 2 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::yield();
    counter = counter + 1;
  });
  std::printf("counter %ld, threads that took part %d\n", counter, started.load());
  return 0;
}
