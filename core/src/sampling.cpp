#include "warpslice/core/sampling.hpp"

#include <atomic>
#include <cstdlib>
#include <limits>
#include <string_view>

#include "span_kernels.hpp"

namespace warpslice {
namespace {

bool cpu_has_avx2() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
}

std::atomic<SpanKernel>& chosen_kernel() {
  static std::atomic<SpanKernel> kernel = [] {
    const char* env = std::getenv("WARPSLICE_SPAN_KERNEL");
    return env != nullptr && std::string_view(env) == "scalar" ? SpanKernel::Scalar : SpanKernel::Best;
  }();
  return kernel;
}

}  // namespace

void set_span_kernel(SpanKernel kernel) { chosen_kernel().store(kernel, std::memory_order_relaxed); }
SpanKernel span_kernel() { return chosen_kernel().load(std::memory_order_relaxed); }
const char* best_span_kernel_name() { return cpu_has_avx2() ? "avx2" : "scalar"; }

namespace detail {

bool use_avx2() { return span_kernel() != SpanKernel::Scalar && cpu_has_avx2(); }

bool use_avx2_span(const GridAxes& axes) {
  if (!use_avx2()) return false;
  const double voxels =
      static_cast<double>(axes.n[0]) * static_cast<double>(axes.n[1]) * static_cast<double>(axes.n[2]);
  return voxels <= static_cast<double>(std::numeric_limits<std::int32_t>::max());
}

}  // namespace detail

}  // namespace warpslice
