#pragma once
// What the live image can show on top of the modality's grey: which element each pixel came
// from, the mesh's edges where the plane cuts it, and inverted elements (a deformation the
// model should not have produced) in red.
#include <cstdint>
#include <span>
#include <vector>

namespace warpslice::probe_demo {

struct Overlays {
  bool element_ids = false;  ///< tint each element's pixels with a colour of its own
  bool mesh_edges = false;   ///< where neighbouring pixels come from different elements
  bool inverted = true;      ///< the pixels of inverted elements in red
};

/// RGBA (4 bytes a pixel, row-major) from `grey` and the per-pixel element ids (negative: no
/// element; may be empty when no overlay needs them). `inverted` lists inverted element ids.
std::vector<std::uint8_t> compose_rgba(int width, int height, std::span<const std::uint8_t> grey,
                                       std::span<const std::int32_t> element_ids,
                                       std::span<const std::int32_t> inverted, const Overlays& overlays);

}  // namespace warpslice::probe_demo
