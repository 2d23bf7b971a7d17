#include "warpslice/modalities/elevational_beam.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

void ElevationalBeam::validate(const std::string& source) const {
  const auto positive = [&](double v, const char* name) {
    if (!std::isfinite(v) || !(v > 0))
      throw InputError(fmt::format("{}: elevational beam: {} must be a positive number, got {}", source, name, v));
  };
  positive(aperture_mm, "aperture_mm");
  positive(focus_depth_mm, "focus_depth_mm");
  positive(focal_width_mm, "focal_width_mm");
  if (focal_width_mm > aperture_mm)
    throw InputError(
        fmt::format("{}: elevational beam: the focal width ({} mm) exceeds the aperture ({} mm); a "
                    "focused beam is narrowest at its focus",
                    source, focal_width_mm, aperture_mm));
  if (samples < 1 || samples > 63 || samples % 2 == 0)
    throw InputError(fmt::format("{}: elevational beam: samples must be odd, 1 to 63, got {}", source, samples));
}

double ElevationalBeam::width_at(double depth_mm) const {
  const double ratio = aperture_mm / focal_width_mm;
  if (ratio <= 1.0) return focal_width_mm;
  const double rayleigh = focus_depth_mm / std::sqrt(ratio * ratio - 1.0);
  const double t = (depth_mm - focus_depth_mm) / rayleigh;
  return focal_width_mm * std::sqrt(1.0 + t * t);
}

std::vector<double> ElevationalBeam::offsets(double max_depth_mm) const {
  if (samples == 1) return {0.0};
  // The width is convex in depth: its largest value over [0, D] is at an end.
  const double widest = std::max(width_at(0.0), width_at(max_depth_mm));
  std::vector<double> o(static_cast<std::size_t>(samples));
  const int half = samples / 2;
  for (int k = 0; k < samples; ++k) o[static_cast<std::size_t>(k)] = widest / 2 * (k - half) / half;
  return o;
}

double ElevationalBeam::weight(double offset_mm, double depth_mm) const {
  if (offset_mm == 0.0) return 1.0;
  const double x = offset_mm / width_at(depth_mm);
  const double w = std::exp(-4.0 * std::numbers::ln2 * x * x);
  return w < kNegligible ? 0.0 : w;
}

}  // namespace warpslice
