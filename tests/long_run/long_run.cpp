// The long run: a probe pressing, sliding and lifting along one closed path, over and over,
// through corotational FEM and the slicer, as a simulator runs all day. It checks that the
// state after the last cycle equals the state after the first (no drift: the warm-started
// Newton solves land on the same equilibria), that resident memory stays flat after warm-up,
// and it counts heap allocations per frame (the slicer's own are zero once warm; see
// tests/core/slicer_allocation_test.cpp).
//   warpslice_long_run [--frames N] [--drift-limit MM] [--memory-limit-kib K]
// Prints one JSON object; exit 0 when both checks hold, 1 when one fails, 2 on bad usage.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "allocation_counter.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/scene/scene.hpp"
#include "warpslice/scene/scene_player.hpp"

namespace {
// AddressSanitizer holds freed memory in a quarantine that grows resident memory for a while by
// design: the resident-memory check means something only without it.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kResidentMemoryChecked = false;
#else
constexpr bool kResidentMemoryChecked = true;
#endif
}  // namespace

namespace {

// One cycle of 40 frames: rest on the surface, press 4 mm, slide 8 mm and tilt the slide back,
// lift; the last key is the first, so the cycle closes.
const char* const kScene = R"({"mesh": {"demo_phantom": {}},
  "source": {"demo_phantom": {"spacing_mm": 0.5}}, "model": {"type": "corotational", "tolerance": 1e-11},
  "probe": {"preset": "linear-38", "depth_mm": 60, "spacing_mm": 0.3},
  "trajectory": {"fps": 10, "keys": [
    {"t": 0.0, "centre": [30, 45, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
    {"t": 1.0, "centre": [30, 45, 86], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
    {"t": 2.0, "centre": [38, 45, 86], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
    {"t": 3.0, "centre": [30, 45, 86], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
    {"t": 3.9, "centre": [30, 45, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
  "ultrasound": {"beam": {"focus_depth_mm": 30, "focal_width_mm": 1.5, "samples": 1}}}
)";

double resident_kib() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return double(resident) * double(::sysconf(_SC_PAGE_SIZE)) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace warpslice;
  long frames = 400;
  double drift_limit = 1e-9, memory_limit_kib = 1024.0;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    const bool has_value = k + 1 < argc;
    if (a == "--frames" && has_value)
      frames = std::atol(argv[++k]);
    else if (a == "--drift-limit" && has_value)
      drift_limit = std::atof(argv[++k]);
    else if (a == "--memory-limit-kib" && has_value)
      memory_limit_kib = std::atof(argv[++k]);
    else {
      std::fprintf(stderr, "usage: warpslice_long_run [--frames N] [--drift-limit MM] [--memory-limit-kib K]\n");
      return 2;
    }
  }
  try {
    ScenePlayer player(parse_scene_json(kScene, "long-run scene"));
    const auto cycle = static_cast<long>(player.num_frames());
    const long cycles = std::max(2L, frames / cycle);
    const long warm_up = cycles < 10 ? 1L : cycles / 10;
    std::vector<Vec3> first_cycle_end;
    double drift = 0.0, rss_min = 1e300, rss_max = 0.0, rss_warm = 0.0;
    long warm_allocations = 0, warm_frames = 0;
    double slowest_ms = 0.0, total_ms = 0.0;
    const auto progress_every = std::max(1L, cycles / 20);
    for (long c = 0; c < cycles; ++c) {
      const long before = testing::allocations();
      for (long k = 0; k < cycle; ++k) {
        const auto start = std::chrono::steady_clock::now();
        const SceneFrame frame = player.render(static_cast<std::size_t>(k));
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        slowest_ms = std::max(slowest_ms, ms), total_ms += ms;
        if (!frame.solve.converged) throw InputError(fmt::format("cycle {} frame {}: {}", c, k, frame.solve.message));
      }
      const std::span<const Vec3> state = player.deformed_nodes();
      if (c == 0)
        first_cycle_end.assign(state.begin(), state.end());
      else
        for (std::size_t n = 0; n < state.size(); ++n) drift = std::max(drift, (state[n] - first_cycle_end[n]).norm());
      if (c >= warm_up) {
        const double rss = resident_kib();
        if (c == warm_up) rss_warm = rss;
        rss_min = std::min(rss_min, rss), rss_max = std::max(rss_max, rss);
        warm_allocations += testing::allocations() - before;
        warm_frames += cycle;
      }
      if ((c + 1) % progress_every == 0)
        std::fprintf(stderr, "\rlong run: cycle %ld of %ld, drift %.3g mm, resident %.0f KiB", c + 1, cycles, drift,
                     resident_kib());
    }
    std::fprintf(stderr, "\n");
    const double growth = rss_max - rss_warm;
    const bool ok = drift <= drift_limit && (growth <= memory_limit_kib || !kResidentMemoryChecked);
    std::printf(
        "{\"frames\": %ld, \"cycles\": %ld, \"frames_per_cycle\": %ld, \"drift_mm\": %.3g, \"drift_limit_mm\": %.3g, "
        "\"resident_kib\": {\"after_warm_up\": %.0f, \"min\": %.0f, \"max\": %.0f, \"growth\": %.0f, \"limit\": %.0f}, "
        "\"resident_memory_checked\": %s, \"allocations_per_frame_after_warm_up\": %.1f, \"ms_per_frame\": {\"mean\": "
        "%.3f, \"slowest\": %.3f}, "
        "\"ok\": %s}\n",
        cycles * cycle, cycles, cycle, drift, drift_limit, rss_warm, rss_min, rss_max, growth, memory_limit_kib,
        kResidentMemoryChecked ? "true" : "false",
        warm_frames > 0 ? double(warm_allocations) / double(warm_frames) : 0.0, total_ms / double(cycles * cycle),
        slowest_ms, ok ? "true" : "false");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warpslice_long_run: error: %s\n", e.what());
    return 1;
  }
}
