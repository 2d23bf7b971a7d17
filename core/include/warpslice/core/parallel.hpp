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

/// Inside a parallel_for body: which of that loop's threads runs it, in [0, min(threads, chunks)).
/// No two bodies of one loop running at once share an index, so a loop's scratch may be kept per
/// index and stay in one core's cache from chunk to chunk. The index is the innermost loop's: a
/// loop run serially inside a body sees 0, so scratch must belong to one loop, not be shared
/// with loops nested in it.
int worker_index();

}  // namespace warpslice
