#pragma once
// Slice images out: .mha/.mhd (exact float32), .exr (float32, OpenEXR), .png (8-bit display).
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "warpslice/core/image_plane.hpp"

namespace warpslice {

/// Intensities [window_low, window_high] map onto 0..255 in a PNG; other formats ignore them.
struct DisplayWindow {
  float low = 0.0f;
  float high = 255.0f;
};

/// The 8-bit display of intensities, as PNG files get it: [window.low, window.high] onto 0..255,
/// clamped, non-finite values black. InputError naming `source` for an empty window.
std::vector<std::uint8_t> windowed_grey(std::span<const float> intensity, const DisplayWindow& window,
                                        const std::string& source);

/// Writes a W x H float image (row-major, row 0 first) by the extension of `path`. In PNG and EXR
/// files pixel row j = 0 is the top row, so an ultrasound plane whose v axis points into the
/// tissue shows the probe at the top, as a scanner does.
void write_image_file(const std::filesystem::path& path, const ImagePlane& plane, std::span<const float> intensity,
                      const DisplayWindow& window = {});

/// A PNG's pixels, for tests and tools: width, height and 8-bit grey values, top row first.
struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};
GreyImage read_png(const std::filesystem::path& path);

/// An EXR's single channel as float, top row first.
struct FloatImage {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;
};
FloatImage read_exr(const std::filesystem::path& path);

}  // namespace warpslice
