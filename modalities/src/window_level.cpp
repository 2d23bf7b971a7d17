#include "warpslice/modalities/window_level.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

struct Preset {
  const char* name;
  double window, level;
};
constexpr Preset kCtPresets[] = {
    {"ct-brain", 80.0, 40.0}, {"ct-soft-tissue", 400.0, 40.0}, {"ct-lung", 1500.0, -600.0}, {"ct-bone", 2500.0, 480.0}};

}  // namespace

void WindowLevel::validate(const std::string& source) const {
  if (!std::isfinite(window) || !std::isfinite(level) || !(window > 0.0))
    throw InputError(
        fmt::format("{}: window must be a positive number and level finite, got W {} L {}", source, window, level));
}

DisplayWindow WindowLevel::display() const {
  return {static_cast<float>(level - window / 2), static_cast<float>(level + window / 2)};
}

WindowLevel ct_window_preset(const std::string& name) {
  for (const Preset& p : kCtPresets)
    if (name == p.name) return {p.window, p.level};
  std::string names;
  for (const Preset& p : kCtPresets) names += (names.empty() ? "" : ", ") + std::string(p.name);
  throw InputError(fmt::format("unknown window preset \"{}\" (known: {}, mr)", name, names));
}

std::vector<std::string> ct_window_preset_names() {
  std::vector<std::string> names;
  for (const Preset& p : kCtPresets) names.emplace_back(p.name);
  return names;
}

WindowLevel percentile_window(const Volume& volume, double low_percent, double high_percent) {
  if (!(low_percent >= 0.0) || !(high_percent <= 100.0) || !(low_percent < high_percent))
    throw InputError(
        fmt::format("percentile window: need 0 <= low < high <= 100, got {} and {}", low_percent, high_percent));
  std::vector<float> values;
  values.reserve(static_cast<std::size_t>(volume.geometry().num_voxels()));
  std::visit(
      [&](const auto& voxels) {
        for (const auto v : voxels)
          if (std::isfinite(static_cast<float>(v))) values.push_back(static_cast<float>(v));
      },
      volume.voxel_data());
  if (values.empty()) throw InputError("percentile window: the volume has no finite voxel");
  // Nearest-rank percentiles.
  const auto rank = [&](double percent) {
    return static_cast<std::size_t>(std::llround(percent / 100.0 * static_cast<double>(values.size() - 1)));
  };
  const std::size_t lo = rank(low_percent), hi = rank(high_percent);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(hi), values.end());
  const float high = values[hi];
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(lo),
                   values.begin() + static_cast<std::ptrdiff_t>(hi));
  const float low = values[lo];
  // A volume of one value (a mask, a flat phantom) still needs a window that float can hold.
  const double level = (static_cast<double>(low) + static_cast<double>(high)) / 2.0;
  const double window =
      std::max(static_cast<double>(high) - static_cast<double>(low), 1e-3 * std::max(1.0, std::abs(level)));
  return {window, level};
}

}  // namespace warpslice
