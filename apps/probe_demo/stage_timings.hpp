#pragma once
// The frame time of each pipeline stage over many frames, and its medians: for the headless
// run's timings.json, the window's readout and the screenshot report alike.
#include <cstddef>
#include <vector>

#include "live_renderer.hpp"

namespace warpslice::probe_demo {

struct StageMedians {  // seconds
  double deformation = 0, slicing = 0, acoustics = 0, display = 0, total = 0;
};

class StageTimings {
 public:
  /// Keeps the last `capacity` frames (0: all of them).
  explicit StageTimings(std::size_t capacity = 0) : m_capacity(capacity) {}
  void add(const LiveFrame& frame);
  std::size_t size() const { return m_deformation.size(); }
  /// Zeros when no frame was added.
  StageMedians medians() const;

 private:
  std::size_t m_capacity;
  std::vector<double> m_deformation, m_slicing, m_acoustics, m_display;
};

}  // namespace warpslice::probe_demo
