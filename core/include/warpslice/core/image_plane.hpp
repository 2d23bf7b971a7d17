#pragma once
// A grid of pixels on a plane in the deformed (world) space.
#include <cstdint>
#include <string>

#include "warpslice/core/types.hpp"

namespace warpslice {

/// Pixel (i, j), i along u and j along v, has its centre at origin + i*spacing[0]*u + j*spacing[1]*v.
struct ImagePlane {
  Vec3 origin{0, 0, 0};
  Vec3 u{1, 0, 0};
  Vec3 v{0, 1, 0};
  Vec2 spacing{1, 1};
  std::array<std::int64_t, 2> size{1, 1};

  /// Largest image this library agrees to allocate (pixels), so a typo cannot exhaust memory.
  static constexpr std::int64_t kMaxPixels = std::int64_t{1} << 28;

  /// Throws InputError (naming `source`) unless u and v are orthonormal (to 1e-6), spacing positive,
  /// size positive and within kMaxPixels, all finite.
  void validate(const std::string& source) const;
  Vec3 normal() const { return u.cross(v); }
  Vec3 pixel_centre(double i, double j) const { return origin + i * spacing[0] * u + j * spacing[1] * v; }
  std::int64_t num_pixels() const { return size[0] * size[1]; }
};

}  // namespace warpslice
