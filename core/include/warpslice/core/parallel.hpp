#pragma once
// The one place work is spread over threads.
#include <cstdint>
#include <memory>
#include <type_traits>

namespace warpslice {

/// Number of threads `requested` resolves to: 0 means all hardware threads.
int resolve_thread_count(int requested);

/// A non-owning reference to a callable taking a chunk [begin, end): unlike std::function it
/// never allocates, so a warm frame of the slicer makes no heap allocation. Valid only while the
/// callable it was made from lives (parallel_for calls it before returning).
class ChunkBody {
 public:
  template <class F>
    requires(!std::is_same_v<std::remove_cvref_t<F>, ChunkBody>)
  ChunkBody(F&& f)  // NOLINT(google-explicit-constructor): lambdas convert implicitly, as to std::function
      : m_object(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        m_call([](void* object, std::int64_t begin, std::int64_t end) {
          (*static_cast<std::remove_reference_t<F>*>(object))(begin, end);
        }) {}
  void operator()(std::int64_t begin, std::int64_t end) const { m_call(m_object, begin, end); }

 private:
  void* m_object;
  void (*m_call)(void*, std::int64_t, std::int64_t);
};

/// Calls body(begin, end) over disjoint chunks of [0, count), on up to `threads` threads
/// (0: all). Chunks are taken dynamically; body must only write state owned by its range.
void parallel_for(std::int64_t count, int threads, std::int64_t chunk, ChunkBody body);

/// Inside a parallel_for body: which of its threads runs it, in [0, threads). A body keeps its
/// scratch per thread with it, so that the scratch stays in that core's cache from chunk to chunk.
int worker_index();

}  // namespace warpslice
