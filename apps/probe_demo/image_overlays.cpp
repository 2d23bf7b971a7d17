#include "image_overlays.hpp"

#include <algorithm>
#include <array>
#include <cstddef>

namespace warpslice::probe_demo {
namespace {

// A bright, well-spread colour per element (a multiplicative hash of the id onto the hue wheel).
std::array<std::uint8_t, 3> element_colour(std::int32_t id) {
  const std::uint32_t h = static_cast<std::uint32_t>(id) * 2654435761u;
  const double hue = double(h >> 8) / double(1u << 24) * 6.0;
  const int sector = static_cast<int>(hue);
  const double f = hue - sector;
  const auto c = [](double v) { return static_cast<std::uint8_t>(60 + 195 * v); };
  switch (sector % 6) {
    case 0: return {c(1), c(f), c(0)};
    case 1: return {c(1 - f), c(1), c(0)};
    case 2: return {c(0), c(1), c(f)};
    case 3: return {c(0), c(1 - f), c(1)};
    case 4: return {c(f), c(0), c(1)};
    default: return {c(1), c(0), c(1 - f)};
  }
}

}  // namespace

std::vector<std::uint8_t> compose_rgba(int width, int height, std::span<const std::uint8_t> grey,
                                       std::span<const std::int32_t> element_ids,
                                       std::span<const std::int32_t> inverted, const Overlays& overlays) {
  if (width < 0 || height < 0) return {};
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (grey.size() < n) return {};  // not an image of this size
  std::vector<std::uint8_t> rgba(4 * n);
  for (std::size_t p = 0; p < n; ++p) {
    rgba[4 * p] = rgba[4 * p + 1] = rgba[4 * p + 2] = grey[p];
    rgba[4 * p + 3] = 255;
  }
  if (element_ids.size() != n) return rgba;
  std::vector<std::int32_t> bad(inverted.begin(), inverted.end());
  std::sort(bad.begin(), bad.end());
  const bool any_inverted = overlays.inverted && !bad.empty();
  if (!overlays.element_ids && !overlays.mesh_edges && !any_inverted) return rgba;
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      const std::size_t p = static_cast<std::size_t>(j) * static_cast<std::size_t>(width) + static_cast<std::size_t>(i);
      const std::int32_t id = element_ids[p];
      if (id < 0) continue;
      std::uint8_t* out = &rgba[4 * p];
      if (overlays.element_ids) {
        const auto c = element_colour(id);
        for (int k = 0; k < 3; ++k) out[k] = static_cast<std::uint8_t>((out[k] + c[k]) / 2);
      }
      if (any_inverted && std::binary_search(bad.begin(), bad.end(), id)) {
        out[0] = static_cast<std::uint8_t>(std::min(255, out[0] / 2 + 160));
        out[1] = static_cast<std::uint8_t>(out[1] / 3);
        out[2] = static_cast<std::uint8_t>(out[2] / 3);
      }
      if (overlays.mesh_edges) {
        const bool edge = (i + 1 < width && element_ids[p + 1] >= 0 && element_ids[p + 1] != id) ||
                          (j + 1 < height && element_ids[p + static_cast<std::size_t>(width)] >= 0 &&
                           element_ids[p + static_cast<std::size_t>(width)] != id);
        if (edge) out[0] = 255, out[1] = 220, out[2] = 60;
      }
    }
  return rgba;
}

}  // namespace warpslice::probe_demo
