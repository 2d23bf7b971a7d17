#pragma once
// The debug-only check tier for hot paths: WS_DCHECK(condition) aborts with the condition, file
// and line when it fails, in debug builds and wherever WARPSLICE_DCHECKS is defined (the
// sanitizer preset turns it on), and compiles to nothing in release builds. It guards what the
// code itself guarantees (indices in range, spans inside their row); bad input is never its job:
// that gets an InputError in every build.
#include <cstdio>
#include <cstdlib>

namespace warpslice::detail {

[[noreturn, gnu::cold, gnu::noinline]] inline void dcheck_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: WS_DCHECK failed: %s\n", file, line, condition);
  std::abort();
}

}  // namespace warpslice::detail

#if defined(WARPSLICE_DCHECKS) || !defined(NDEBUG)
#define WS_DCHECK_IS_ON 1
#define WS_DCHECK(condition) \
  ((condition) ? static_cast<void>(0) : ::warpslice::detail::dcheck_failed(#condition, __FILE__, __LINE__))
#else
#define WS_DCHECK_IS_ON 0
// Unevaluated, so the condition still compiles (and its names count as used) in release builds.
#define WS_DCHECK(condition) static_cast<void>(sizeof((condition) ? 1 : 0))
#endif
