#pragma once
// Runs a third-party reader that cannot be trusted with hostile input (OpenMesh crashes, hangs and
// allocates without bound on some malformed files) in a child process, bounded in time and
// memory: a crash, a hang or an allocation failure there becomes an InputError here, and the
// caller's process is never at risk. The child's stdout and stderr go to /dev/null.
#include <functional>
#include <string>

namespace warpslice {

struct IsolationLimits {
  double seconds = 60.0;  ///< wall-clock bound; the child is killed past it
  /// Address-space bound for the child in bytes (0: the memory budget). Not applied in
  /// sanitizer builds, whose shadow memory needs the address space.
  double bytes = 0.0;
};

/// Calls `work` in a forked child and returns the bytes it returned. Throws InputError
/// "<what>: <reason>" when the child throws (its message), is killed by a signal, exceeds the
/// limits or dies without an answer; IoError when no child can be started.
std::string call_isolated(const std::function<std::string()>& work, const std::string& what,
                          const IsolationLimits& limits = {});

}  // namespace warpslice
